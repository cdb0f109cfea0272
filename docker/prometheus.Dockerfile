# Prometheus for docker-compose.yml's "monitoring" profile, from Debian's own
# `prometheus` package on the same base as the dpnav image, so it builds
# where no image registry can be reached. (The public image works as well:
# PROMETHEUS_IMAGE=prom/prometheus:v2.53.0, see docker/README.md; it uses the
# same paths.)
#
# Build from the repository root (the compose file does this):
#   docker build -f docker/prometheus.Dockerfile -t dpnav-prometheus:latest docker
FROM debian:bookworm-slim

RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
      prometheus \
 && rm -rf /var/lib/apt/lists/* \
 && install -d -o prometheus -g prometheus -m 0750 /prometheus

# docker-compose.yml mounts docker/prometheus.yml here.
COPY prometheus.yml /etc/prometheus/prometheus.yml

USER prometheus
WORKDIR /prometheus
VOLUME ["/prometheus"]
EXPOSE 9090

# The public image's defaults: configuration, data folder, listen address.
ENTRYPOINT ["/usr/bin/prometheus"]
CMD ["--config.file=/etc/prometheus/prometheus.yml", \
     "--storage.tsdb.path=/prometheus", \
     "--web.listen-address=0.0.0.0:9090"]
