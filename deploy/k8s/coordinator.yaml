# One farm render as a Kubernetes Job: the coordinator renders the scene bundle from the
# ConfigMap "rayfarm-scene" with the workers of workers.yaml, listening on port 5555 behind
# the Service "rayfarm-coordinator". The image lands on the PersistentVolumeClaim
# "rayfarm-output".
#   rayfarm bundle scenes/showcase.sdl -o showcase.rfb
#   kubectl create configmap rayfarm-scene --from-file=scene.rfb=showcase.rfb
#   kubectl apply -f deploy/k8s/
# The bundle is the scene and every file it reads (includes, meshes, textures) in one file,
# so the ConfigMap has one key and no folder names to map (a ConfigMap holds at most 1 MiB:
# a larger bundle goes on a volume instead).
# Keys (deploy/README.md, "Keys"): the Secret "rayfarm-coordinator-key" holds coordinator.key,
# "rayfarm-authorized-workers" the admitted workers' NAME.pub files.
apiVersion: v1
kind: Service
metadata:
  name: rayfarm-coordinator
spec:
  selector:
    app: rayfarm-coordinator
  ports:
    - name: farm
      port: 5555
      targetPort: 5555
---
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: rayfarm-output
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: rayfarm-render
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app: rayfarm-coordinator
    spec:
      restartPolicy: Never
      securityContext:
        fsGroup: 10001  # makes the Secrets' files readable by the image's user
      containers:
        - name: coordinator
          image: rayfarm:latest
          # A Secret's files are group-readable, which the key check refuses for a secret key:
          # copy it 0600 into memory first.
          command: ["/bin/sh", "-c"]
          args:
            - >-
              install -m 600 /secrets/coordinator.key /run/rayfarm/coordinator.key &&
              exec /usr/local/bin/rayfarm render /scene/scene.rfb -o /out/image.png
              --listen 'tcp://*:5555' --key /run/rayfarm/coordinator.key
              --authorized-workers /authorized-workers --worker-timeout 120
              --stats /out/stats.json
          ports:
            - containerPort: 5555
          resources:
            requests: {cpu: "500m", memory: "512Mi"}
          volumeMounts:
            - {name: scene, mountPath: /scene, readOnly: true}
            - {name: out, mountPath: /out}
            - {name: key, mountPath: /secrets, readOnly: true}
            - {name: authorized-workers, mountPath: /authorized-workers, readOnly: true}
            - {name: run, mountPath: /run/rayfarm}
      volumes:
        - name: key
          secret:
            secretName: rayfarm-coordinator-key
        # Updated in place when the Secret changes: removing a key revokes that worker.
        - name: authorized-workers
          secret:
            secretName: rayfarm-authorized-workers
        - name: run
          emptyDir:
            medium: Memory
            sizeLimit: 1Mi
        - name: scene
          configMap:
            name: rayfarm-scene
        - name: out
          persistentVolumeClaim:
            claimName: rayfarm-output
