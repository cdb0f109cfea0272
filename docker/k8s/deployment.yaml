# dpnav-server replicas sharing one map store (pvc.yaml). Probes use the
# kubelet's native gRPC probe (Kubernetes >= 1.24) against grpc.health.v1,
# which the server answers NOT_SERVING until its store is read and again while
# it drains on SIGTERM.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: dpnav-planner
  labels:
    app.kubernetes.io/name: dpnav-planner
    app.kubernetes.io/part-of: dpnav
spec:
  replicas: 3
  selector:
    matchLabels:
      app.kubernetes.io/name: dpnav-planner
  strategy:
    type: RollingUpdate
    rollingUpdate:
      maxUnavailable: 0
      maxSurge: 1
  template:
    metadata:
      labels:
        app.kubernetes.io/name: dpnav-planner
        app.kubernetes.io/part-of: dpnav
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "9090"
        prometheus.io/path: /metrics
    spec:
      # Longer than the server's lame duck + drain (DPNAV_LAME_DUCK +
      # DPNAV_SHUTDOWN_GRACE below), so SIGKILL never cuts a drain short.
      terminationGracePeriodSeconds: 30
      automountServiceAccountToken: false
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
        seccompProfile:
          type: RuntimeDefault
      topologySpreadConstraints:
        - maxSkew: 1
          topologyKey: kubernetes.io/hostname
          whenUnsatisfiable: ScheduleAnyway
          labelSelector:
            matchLabels:
              app.kubernetes.io/name: dpnav-planner
      containers:
        - name: planner
          image: dpnav:latest
          imagePullPolicy: IfNotPresent
          ports:
            - name: grpc
              containerPort: 50051
            - name: metrics
              containerPort: 9090
          env:
            - name: DPNAV_LISTEN
              value: "0.0.0.0"
            - name: DPNAV_PORT
              value: "50051"
            - name: DPNAV_METRICS_PORT
              value: "9090"
            - name: DPNAV_MAP_STORE
              value: /var/lib/dpnav/maps
            # On SIGTERM: report NOT_SERVING for 5 s (the pod leaves the
            # Service's endpoints, clients' retries move to other replicas),
            # then drain in-flight calls for up to 15 s; 5 + 15 < the pod's
            # terminationGracePeriodSeconds (30).
            - name: DPNAV_LAME_DUCK
              value: 5s
            - name: DPNAV_SHUTDOWN_GRACE
              value: 15s
            # Planning threads = the CPU limit (rounded up); the default (the
            # node's cores) would oversubscribe a limited container.
            - name: DPNAV_WORKERS
              valueFrom:
                resourceFieldRef:
                  containerName: planner
                  resource: limits.cpu
                  divisor: "1"
          resources:
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            allowPrivilegeEscalation: false
            readOnlyRootFilesystem: true
            capabilities:
              drop: ["ALL"]
          # Reading a large store at start can take a while: allow up to 5 min
          # before liveness applies.
          startupProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            failureThreshold: 60
          readinessProbe:
            grpc:
              port: 50051
            periodSeconds: 5
            timeoutSeconds: 2
            failureThreshold: 2
          livenessProbe:
            grpc:
              port: 50051
            periodSeconds: 10
            timeoutSeconds: 5
            failureThreshold: 3
          volumeMounts:
            - name: maps
              mountPath: /var/lib/dpnav/maps
            - name: tmp
              mountPath: /tmp
      volumes:
        - name: maps
          persistentVolumeClaim:
            claimName: dpnav-maps
        - name: tmp
          emptyDir:
            sizeLimit: 64Mi
