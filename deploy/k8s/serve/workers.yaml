# Workers of the service in serve.yaml: they connect to its Service "rayfarm-serve-farm",
# stay connected across jobs (keeping the scenes they have by content hash) and reconnect with
# back-off while serve restarts. Scale with:
#   kubectl scale deployment rayfarm-serve-worker --replicas=16
# Keys: the Secret "rayfarm-worker-key" holds worker.key and coordinator.pub (deploy/README.md,
# "Keys"); the replicas share that key and the coordinator admits its .pub.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rayfarm-serve-worker
spec:
  replicas: 4
  selector:
    matchLabels:
      app: rayfarm-serve-worker
  template:
    metadata:
      labels:
        app: rayfarm-serve-worker
    spec:
      # SIGTERM makes a worker hand its tiles back; give it time to finish saying so.
      terminationGracePeriodSeconds: 30
      securityContext:
        fsGroup: 10001  # makes the Secret's files readable by the worker's user
      containers:
        - name: worker
          image: rayfarm:latest
          # A Secret's files are group-readable, which the key check refuses for a secret key:
          # copy it 0600 into memory first.
          command: ["/bin/sh", "-c"]
          args:
            - >-
              install -m 600 /secrets/worker.key /run/rayfarm/worker.key &&
              exec /usr/local/bin/rayfarm-worker --connect tcp://rayfarm-serve-farm:5555
              --threads 2 --key /run/rayfarm/worker.key
              --coordinator-key /secrets/coordinator.pub
          resources:
            requests: {cpu: "2", memory: "1Gi"}
            limits: {cpu: "2", memory: "2Gi"}
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
          volumeMounts:
            - {name: keys, mountPath: /secrets, readOnly: true}
            - {name: run, mountPath: /run/rayfarm}
      volumes:
        - name: keys
          secret:
            secretName: rayfarm-worker-key
        - name: run
          emptyDir:
            medium: Memory
            sizeLimit: 1Mi
