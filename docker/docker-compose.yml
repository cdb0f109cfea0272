# dpnav on one Docker host: N planner replicas sharing one map store, a load
# test (profile "loadtest") and Prometheus (profile "monitoring").
# See docker/README.md. Validated in CI by scripts/check-deploy.sh
# (`docker-compose -f docker/docker-compose.yml config -q`, docker-compose 1.29.2).
#
#   docker-compose -f docker/docker-compose.yml build
#   docker-compose -f docker/docker-compose.yml up -d                 # 3 planners
#   docker-compose -f docker/docker-compose.yml up -d --scale planner=5
#   docker-compose -f docker/docker-compose.yml --profile loadtest run --rm -T loadtest > loadtest.json
#   docker-compose -f docker/docker-compose.yml --profile monitoring up -d prometheus
version: "3.9"

x-dpnav-build: &dpnav-build
  context: ..
  dockerfile: docker/Dockerfile

services:
  planner:
    image: ${DPNAV_IMAGE:-dpnav:latest}
    build: *dpnav-build
    deploy:
      # `up --scale planner=N` overrides this.
      replicas: 3
    environment:
      DPNAV_LISTEN: 0.0.0.0
      DPNAV_PORT: "50051"
      DPNAV_METRICS_PORT: "9090"
      DPNAV_MAP_STORE: /var/lib/dpnav/maps
      # One planning thread per replica by default: the replicas share the host's cores.
      DPNAV_WORKERS: ${DPNAV_WORKERS:-1}
      # Drain time on SIGTERM; below stop_grace_period, after which Docker kills.
      DPNAV_SHUTDOWN_GRACE: ${DPNAV_SHUTDOWN_GRACE:-10s}
    volumes:
      # One named volume mounted by every replica: the shared map store. A map
      # registered through any replica is found by all of them.
      - maps:/var/lib/dpnav/maps
    ports:
      # Host port ranges so that every replica gets its own host port (one per
      # replica, up to 9; `docker-compose port --index=N planner 50051` tells
      # which). Containers reach each other on the compose network directly.
      - "${DPNAV_PUBLISH_ADDR:-127.0.0.1}:${DPNAV_GRPC_PORTS:-50051-50059}:50051"
      - "${DPNAV_PUBLISH_ADDR:-127.0.0.1}:${DPNAV_METRICS_PORTS:-9191-9199}:9090"
    # Graceful shutdown: SIGTERM, the server drains, then exits 0.
    stop_grace_period: 30s
    restart: unless-stopped

  loadtest:
    image: ${DPNAV_IMAGE:-dpnav:latest}
    build: *dpnav-build
    profiles: ["loadtest"]
    depends_on:
      planner:
        condition: service_healthy
    environment:
      # dns:/// makes gRPC resolve every replica's address (Docker's DNS answers
      # the service name with all of them); the client's service config picks
      # round_robin over them.
      LOADTEST_TARGET: ${LOADTEST_TARGET:-dns:///planner:50051}
      LOADTEST_MAP: ${LOADTEST_MAP:-/usr/share/dpnav/maps/warehouse.json}
      LOADTEST_REQUESTS: ${LOADTEST_REQUESTS:-2000}
      LOADTEST_SEED: ${LOADTEST_SEED:-1}
      # Closed loop with this many calls in flight, unless LOADTEST_RATE
      # (requests per second, open loop) is set.
      LOADTEST_CONCURRENCY: ${LOADTEST_CONCURRENCY:-16}
      LOADTEST_RATE: ${LOADTEST_RATE:-}
      LOADTEST_DURATION: ${LOADTEST_DURATION:-30}
    entrypoint: ["/bin/sh", "-ec"]
    # Progress goes to stderr, the load tester's JSON report to stdout.
    command:
      - |
        out=$$(mktemp -d)
        i=0
        until dpnav --server "$$LOADTEST_TARGET" --deadline-ms 2000 health >/dev/null 2>&1; do
          i=$$((i + 1))
          if [ "$$i" -ge 60 ]; then echo "loadtest: planners not SERVING after 60 s" >&2; exit 1; fi
          sleep 1
        done
        echo "loadtest: registering $$LOADTEST_MAP" >&2
        dpnav --server "$$LOADTEST_TARGET" register "$$LOADTEST_MAP" >&2
        dpnav-loadtest synth --map "$$LOADTEST_MAP" --requests "$$LOADTEST_REQUESTS" \
          --seed "$$LOADTEST_SEED" --out "$$out/replay" >&2
        if [ -n "$$LOADTEST_RATE" ]; then load="--rate $$LOADTEST_RATE"
        else load="--concurrency $$LOADTEST_CONCURRENCY"; fi
        echo "loadtest: $$load for $$LOADTEST_DURATION s against $$LOADTEST_TARGET" >&2
        dpnav-loadtest run --target "$$LOADTEST_TARGET" --replay "$$out/replay" $$load \
          --duration "$$LOADTEST_DURATION" --json "$$out/report.json" >&2
        cat "$$out/report.json"

  prometheus:
    # Built from Debian's prometheus package (docker/prometheus.Dockerfile), so
    # no registry is needed. With one: PROMETHEUS_IMAGE=prom/prometheus:v2.53.0
    # and `pull prometheus`, then `up --no-build` (same paths and flags).
    image: ${PROMETHEUS_IMAGE:-dpnav-prometheus:latest}
    build:
      context: .
      dockerfile: prometheus.Dockerfile
    profiles: ["monitoring"]
    depends_on:
      - planner
    volumes:
      - ./prometheus.yml:/etc/prometheus/prometheus.yml:ro
      - prometheus-data:/prometheus
    ports:
      - "${DPNAV_PUBLISH_ADDR:-127.0.0.1}:${PROMETHEUS_PORT:-9090}:9090"
    restart: unless-stopped

volumes:
  maps:
  prometheus-data:
