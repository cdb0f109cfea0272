# The namespace the planners run in; the Service's cluster DNS name is
# dpnav-planner.dpnav.svc.cluster.local (change `namespace:` in
# kustomization.yaml to move everything).
apiVersion: v1
kind: Namespace
metadata:
  name: dpnav
  labels:
    app.kubernetes.io/part-of: dpnav
