# The shared map store: every replica mounts the same volume read-write, so
# the access mode must be ReadWriteMany and the storage class must support it
# (NFS, CephFS, Azure Files, Amazon EFS, Filestore, ...). Set storageClassName
# to such a class if the cluster's default one is ReadWriteOnce only.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: dpnav-maps
  labels:
    app.kubernetes.io/name: dpnav-planner
    app.kubernetes.io/part-of: dpnav
spec:
  accessModes: ["ReadWriteMany"]
  # storageClassName: nfs-client
  resources:
    requests:
      storage: 1Gi
