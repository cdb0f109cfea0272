# kubectl apply -k docker/k8s   (see docker/README.md)
apiVersion: kustomize.config.k8s.io/v1beta1
kind: Kustomization
namespace: dpnav
resources:
  - namespace.yaml
  - pvc.yaml
  - deployment.yaml
  - service.yaml
# Point at the registry the image was pushed to, e.g.
#   kustomize edit set image dpnav=registry.example.com/dpnav:0.1.0
images:
  - name: dpnav
    newTag: latest
