# The farm as a service on Kubernetes: one long-lived `rayfarm serve` (its queue of jobs in
# SQLite on the PersistentVolumeClaim "rayfarm-serve-state"), the workers of workers.yaml
# beside it on the Service "rayfarm-serve-farm" (port 5555), and the HTTP API and dashboard
# on the Service "rayfarm-serve-http" (port 8080). Jobs come with `rayfarm submit`.
#   kubectl apply -f deploy/k8s/serve/
#   kubectl port-forward service/rayfarm-serve-http 8080:8080 &
#   RAYFARM_TOKEN=$(cat http-token) rayfarm submit scene.sdl --server http://127.0.0.1:8080
# (deploy/k8s/coordinator.yaml is the other form: one render as a Job, no queue.)
# Secrets (deploy/README.md, "Keys" and "Kubernetes"): "rayfarm-coordinator-key" holds
# coordinator.key, "rayfarm-authorized-workers" the admitted workers' NAME.pub files,
# "rayfarm-http-token" the API's token (key "token"): the API listens on the pod's address,
# not on loopback, and serve refuses that without a token.
apiVersion: v1
kind: Service
metadata:
  name: rayfarm-serve-farm
spec:
  selector:
    app: rayfarm-serve
  ports:
    - name: farm
      port: 5555
      targetPort: farm
---
apiVersion: v1
kind: Service
metadata:
  name: rayfarm-serve-http
spec:
  selector:
    app: rayfarm-serve
  ports:
    - name: http
      port: 8080
      targetPort: http
---
# The state: jobs, their bundles and every accepted tile. SQLite in WAL mode wants a local
# file system (block storage: ReadWriteOnce), not NFS, whose locks it cannot trust.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rayfarm-serve-state
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 10Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: rayfarm-serve
spec:
  # One service per state: serve locks its --state directory, and Recreate stops the old pod
  # (which then lets the volume go) before the new one starts. Jobs continue where they were.
  replicas: 1
  strategy:
    type: Recreate
  selector:
    matchLabels:
      app: rayfarm-serve
  template:
    metadata:
      labels:
        app: rayfarm-serve
    spec:
      # SIGTERM stops serve in order; what it accepted is in the database already.
      terminationGracePeriodSeconds: 30
      securityContext:
        fsGroup: 10001  # makes the Secrets' files and the volume usable by the image's user
      containers:
        - name: serve
          image: rayfarm:latest
          # A Secret's files are group-readable, which the key check refuses for a secret key:
          # copy it 0600 into memory first.
          command: ["/bin/sh", "-c"]
          args:
            - >-
              install -m 600 /secrets/coordinator.key /run/rayfarm/coordinator.key &&
              exec /usr/local/bin/rayfarm serve --state /state
              --listen 'tcp://*:5555' --key /run/rayfarm/coordinator.key
              --authorized-workers /authorized-workers
              --http 0.0.0.0:8080 --http-token /http-token/token
          ports:
            - {name: farm, containerPort: 5555}
            - {name: http, containerPort: 8080}
          # The probes ask GET /api/health, which serve answers without the token (a probe
          # can send no Secret, and the answer names no job): 200 while its farm loop ticks
          # (every turn, at least every 50 ms) and its database reads; 503 once the loop has
          # not ticked for 10 s, stuck or stopped, although its HTTP threads still answer.
          startupProbe:
            httpGet: {path: /api/health, port: http}
            periodSeconds: 2
            failureThreshold: 60  # a large database may take a while to check and open
          readinessProbe:
            httpGet: {path: /api/health, port: http}
            periodSeconds: 5
          # A minute stuck before a restart: loading a large scene onto the board holds the
          # loop for a few seconds, and a restart would load it again.
          livenessProbe:
            httpGet: {path: /api/health, port: http}
            periodSeconds: 20
            timeoutSeconds: 5
            failureThreshold: 3
          resources:
            requests: {cpu: "500m", memory: "512Mi"}
          securityContext:
            runAsNonRoot: true
            runAsUser: 10001
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
          volumeMounts:
            - {name: state, mountPath: /state}
            - {name: key, mountPath: /secrets, readOnly: true}
            - {name: authorized-workers, mountPath: /authorized-workers, readOnly: true}
            - {name: http-token, mountPath: /http-token, readOnly: true}
            - {name: run, mountPath: /run/rayfarm}
            - {name: tmp, mountPath: /tmp}  # SQLite's temporary files
      volumes:
        - name: state
          persistentVolumeClaim:
            claimName: rayfarm-serve-state
        - name: key
          secret:
            secretName: rayfarm-coordinator-key
        # Updated in place when the Secret changes: removing a key revokes that worker.
        - name: authorized-workers
          secret:
            secretName: rayfarm-authorized-workers
        - name: http-token
          secret:
            secretName: rayfarm-http-token
        - name: run
          emptyDir:
            medium: Memory
            sizeLimit: 1Mi
        - name: tmp
          emptyDir:
            sizeLimit: 1Gi
