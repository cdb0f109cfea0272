# Headless Service (no cluster IP): the cluster DNS answers
# dpnav-planner.<namespace>.svc.cluster.local with one A record per READY pod,
# so a gRPC client with target
#   dns:///dpnav-planner.<namespace>.svc.cluster.local:50051
# and the round_robin policy spreads calls over every replica itself. (Behind
# a normal ClusterIP Service, one long-lived HTTP/2 connection would pin all
# of a client's calls to one pod.)
apiVersion: v1
kind: Service
metadata:
  name: dpnav-planner
  labels:
    app.kubernetes.io/name: dpnav-planner
    app.kubernetes.io/part-of: dpnav
spec:
  clusterIP: None
  selector:
    app.kubernetes.io/name: dpnav-planner
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
      protocol: TCP
      appProtocol: grpc
    - name: metrics
      port: 9090
      targetPort: metrics
      protocol: TCP
