#!/usr/bin/env bash
# The deployment tested for real: builds docker/Dockerfile and runs the
# docker/docker-compose.yml topology on a local Docker engine.
#   1. A Docker engine: the running one, or Debian's docker.io installed and
#      dockerd started here (and stopped again at the end, by its PID).
#   2. The base images debian:bookworm(-slim): present, pulled, or (no
#      registry reachable) made from Debian's archive with debootstrap; the
#      tarball is cached in $DPNAV_CACHE_DIR (/var/cache/dpnav) for later runs.
#   3. The images dpnav:check and dpnav-prometheus:check (BuildKit, host
#      network for apt).
#   4. With docker-compose (project dpnav-check, ports on 127.0.0.1 only):
#      three planner replicas healthy; a map registered through one is
#      planned on through each of the others; the loadtest profile (open loop
#      at $LOADTEST_RATE req/s for $LOADTEST_DURATION s) with one replica
#      killed (SIGKILL) in the middle: no failed call; the killed replica,
#      started again, serves the map from the shared store; Prometheus (the
#      monitoring profile) scrapes a replica; SIGTERM stops every replica
#      with exit code 0 within its grace period.
#   5. Always (trap): containers, networks and volumes of the project removed,
#      the images too with --remove-images, the engine stopped if started here.
# The check talks only to the containers' ports published on 127.0.0.1 (the
# CLI runs from the image on the host's network) and the containers only to
# each other. Every wait is bounded.
#
# Usage: bash scripts/check-compose.sh [--remove-images]     (as root)
# Environment: CI=true makes a missing engine a failure (else a skip);
#   LOADTEST_RATE (1500), LOADTEST_DURATION (20), DPNAV_CACHE_DIR,
#   DPNAV_CHECK_BASE=auto|pull|debootstrap (auto: pull, else debootstrap).
# Exit status 0 = all checks passed (or skipped outside CI: no engine).
set -euo pipefail
cd "$(dirname "$0")/.." || exit 2

# All in one function, so bash has read the whole file before anything runs
# (an edit of the file during a run cannot change what the run does).
main() {

REMOVE_IMAGES=0
case "${1:-}" in
  "") ;;
  --remove-images) REMOVE_IMAGES=1 ;;
  *) echo "usage: $0 [--remove-images]" >&2; exit 2 ;;
esac

START=$SECONDS
PROJECT=dpnav-check
IMAGE=dpnav:check
PROM_IMAGE=dpnav-prometheus:check
CACHE_DIR=${DPNAV_CACHE_DIR:-/var/cache/dpnav}
BASE_MODE=${DPNAV_CHECK_BASE:-auto}
RATE=${LOADTEST_RATE:-1500}
DURATION=${LOADTEST_DURATION:-20}
# Host ports of the check (127.0.0.1 only), away from the defaults a
# developer's own stack or server may hold.
GRPC_PORTS=45051-45059
METRICS_PORTS=45191-45199
PROM_PORT=45090
LABEL=org.dpnav.check=1  # On the images built here.
WORK=$(mktemp -d /tmp/dpnav-check-compose.XXXXXX)

say() { printf 'check-compose: [%4ds] %s\n' "$((SECONDS - START))" "$*"; }
fail() {
  printf 'check-compose: FAIL: %s\n' "$*" >&2
  exit 1
}

# Debian's docker.io CLI speaks BuildKit without the buildx plugin; a newer
# CLI elsewhere on PATH may not.
DOCKER=docker
[ -x /usr/bin/docker ] && DOCKER=/usr/bin/docker
docker() { timeout "${DOCKER_TIMEOUT:-300}" "$DOCKER" "$@"; }
export COMPOSE_PROJECT_NAME=$PROJECT DPNAV_IMAGE=$IMAGE PROMETHEUS_IMAGE=$PROM_IMAGE \
  DPNAV_PUBLISH_ADDR=127.0.0.1 DPNAV_GRPC_PORTS=$GRPC_PORTS DPNAV_METRICS_PORTS=$METRICS_PORTS \
  PROMETHEUS_PORT=$PROM_PORT DPNAV_SHUTDOWN_GRACE=10s DPNAV_WORKERS=1
unset LOADTEST_TARGET LOADTEST_MAP LOADTEST_REQUESTS LOADTEST_SEED LOADTEST_CONCURRENCY \
  LOADTEST_RATE LOADTEST_DURATION
compose() {
  timeout "${COMPOSE_TIMEOUT:-300}" docker-compose -f docker/docker-compose.yml \
    --profile loadtest --profile monitoring "$@"
}

# --- Cleanup, on every exit ----------------------------------------------------
DOCKERD_PID=""
CONTAINERD_PID=""
ENGINE_UP=0
cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  if [ "$ENGINE_UP" = 1 ]; then
    if [ "$rc" -ne 0 ]; then
      say "logs of the planners (last 30 lines each):"
      COMPOSE_TIMEOUT=60 compose logs --no-color --tail=30 planner 2>&1 | sed 's/^/  /'
    fi
    say "tearing down project $PROJECT (containers, networks, volumes)"
    COMPOSE_TIMEOUT=180 compose down --volumes --remove-orphans --timeout 15 >"$WORK/down.log" 2>&1 ||
      cat "$WORK/down.log" >&2
    # Whatever `down` missed (a `run` container of a killed client).
    local left
    left=$(DOCKER_TIMEOUT=30 docker ps -aq --filter "label=com.docker.compose.project=$PROJECT")
    [ -n "$left" ] && DOCKER_TIMEOUT=60 docker rm -f $left >/dev/null
    left=$(DOCKER_TIMEOUT=30 docker volume ls -q --filter "label=com.docker.compose.project=$PROJECT")
    [ -n "$left" ] && DOCKER_TIMEOUT=60 docker volume rm -f $left >/dev/null
    # Earlier builds of the images, untagged by this one (the build cache
    # stays: it makes the next build on this machine fast).
    DOCKER_TIMEOUT=120 docker image prune -f --filter "label=$LABEL" >/dev/null 2>&1
    if [ "$REMOVE_IMAGES" = 1 ]; then
      say "removing images $IMAGE $PROM_IMAGE and the build cache"
      DOCKER_TIMEOUT=120 docker image rm -f "$IMAGE" "$PROM_IMAGE" >/dev/null 2>&1
      DOCKER_TIMEOUT=300 docker builder prune -af >/dev/null 2>&1
    fi
    left=$(DOCKER_TIMEOUT=30 docker ps -aq --filter "label=com.docker.compose.project=$PROJECT")
    [ -n "$left" ] && { echo "check-compose: FAIL: containers left behind: $left" >&2; rc=1; }
  fi
  if [ -n "$DOCKERD_PID" ]; then
    say "stopping the dockerd started here (pid $DOCKERD_PID)"
    kill -TERM "$DOCKERD_PID" 2>/dev/null
    for _ in $(seq 60); do kill -0 "$DOCKERD_PID" 2>/dev/null || break; sleep 0.5; done
    if kill -0 "$DOCKERD_PID" 2>/dev/null; then
      echo "check-compose: dockerd did not stop in 30 s; killing it" >&2
      kill -KILL "$DOCKERD_PID" 2>/dev/null
    fi
    # Its own containerd stops with it; if it outlived it, stop that too.
    if [ -n "$CONTAINERD_PID" ] && kill -0 "$CONTAINERD_PID" 2>/dev/null; then
      kill -TERM "$CONTAINERD_PID" 2>/dev/null
      sleep 2
      kill -KILL "$CONTAINERD_PID" 2>/dev/null
    fi
  fi
  rm -rf "$WORK"
  say "done in $((SECONDS - START)) s (exit $rc)"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# Fail in CI, skip elsewhere: for what a machine cannot do at all.
cannot() {
  if [ "${CI:-}" = true ]; then fail "$*"; fi
  say "SKIP: $*"
  exit 0
}

# --- 1. Docker engine ---------------------------------------------------------
engine_answers() { DOCKER_TIMEOUT=10 docker info >/dev/null 2>&1; }
[ "$(id -u)" -eq 0 ] || { engine_answers || cannot "not root and no Docker engine answers"; }
export DEBIAN_FRONTEND=noninteractive
apt_install() {  # apt_install PACKAGE...: only those missing
  local missing=()
  for p in "$@"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  say "installing ${missing[*]}"
  timeout 600 apt-get install -y -q --no-install-recommends "${missing[@]}" >"$WORK/apt.log" 2>&1 || {
    timeout 300 apt-get update -q >>"$WORK/apt.log" 2>&1
    timeout 600 apt-get install -y -q --no-install-recommends "${missing[@]}" >>"$WORK/apt.log" 2>&1
  } || { tail -20 "$WORK/apt.log" >&2; fail "apt-get install ${missing[*]} failed"; }
}
command -v docker-compose >/dev/null 2>&1 || apt_install docker-compose
command -v python3 >/dev/null 2>&1 || apt_install python3

if engine_answers; then
  say "using the running Docker engine"
else
  apt_install docker.io
  [ -x /usr/bin/docker ] && DOCKER=/usr/bin/docker
  say "starting dockerd"
  # No default bridge, no iptables rules, no forwarding sysctl: the build
  # uses the host's network, and the compose network needs none of them
  # (published ports go through docker-proxy on 127.0.0.1). Low priority:
  # the machine is shared while developers iterate.
  nice -n 10 dockerd --bridge=none --iptables=false --ip-forward=false \
    >"$WORK/dockerd.log" 2>&1 &
  DOCKERD_PID=$!
  for _ in $(seq 120); do
    engine_answers && break
    kill -0 "$DOCKERD_PID" 2>/dev/null || break
    sleep 0.5
  done
  if ! engine_answers; then
    tail -30 "$WORK/dockerd.log" >&2
    cannot "the Docker engine did not start (dockerd log above)"
  fi
  CONTAINERD_PID=$(pgrep -P "$DOCKERD_PID" -x containerd || true)
fi
ENGINE_UP=1
say "engine: $(DOCKER_TIMEOUT=10 docker version --format '{{.Server.Version}}'), storage $(DOCKER_TIMEOUT=10 docker info --format '{{.Driver}}'), cgroup $(DOCKER_TIMEOUT=10 docker info --format '{{.CgroupVersion}}')"
# Leftovers of an interrupted earlier run.
COMPOSE_TIMEOUT=120 compose down --volumes --remove-orphans --timeout 5 >/dev/null 2>&1 || true

# --- 2. Base images -------------------------------------------------------------
have_image() { DOCKER_TIMEOUT=20 docker image inspect "$1" >/dev/null 2>&1; }
if have_image debian:bookworm && have_image debian:bookworm-slim; then
  say "base images debian:bookworm and debian:bookworm-slim present"
else
  pulled=0
  if [ "$BASE_MODE" != debootstrap ]; then
    say "pulling debian:bookworm and debian:bookworm-slim"
    if DOCKER_TIMEOUT=120 docker pull -q debian:bookworm >/dev/null 2>&1 &&
      DOCKER_TIMEOUT=120 docker pull -q debian:bookworm-slim >/dev/null 2>&1; then
      pulled=1
    elif [ "$BASE_MODE" = pull ]; then
      fail "cannot pull debian:bookworm (DPNAV_CHECK_BASE=pull)"
    else
      say "no registry reachable: making the base image with debootstrap"
    fi
  fi
  if [ "$pulled" = 0 ]; then
    tarball=$CACHE_DIR/debian-bookworm-minbase.tar
    if [ -s "$tarball" ]; then
      say "base tarball cached: $tarball"
    else
      apt_install debootstrap
      mkdir -p "$CACHE_DIR"
      root=$WORK/rootfs
      if ! timeout 1200 debootstrap --variant=minbase bookworm "$root" \
        http://deb.debian.org/debian >"$WORK/debootstrap.log" 2>&1; then
        tail -20 "$WORK/debootstrap.log" >&2
        fail "debootstrap failed"
      fi
      # The sources of Debian's own image (updates and security too), and
      # no downloaded packages or lists.
      rm -f "$root/etc/apt/sources.list"
      cat >"$root/etc/apt/sources.list.d/debian.sources" <<'EOF'
Types: deb
URIs: http://deb.debian.org/debian
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: http://deb.debian.org/debian-security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
      rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/lib/apt/lists/* "$root"/tmp/*
      tar --numeric-owner -C "$root" -cf "$tarball.part" .
      mv "$tarball.part" "$tarball"
      rm -rf "$root"
      say "base tarball made: $tarball ($(du -h "$tarball" | cut -f1))"
    fi
    DOCKER_TIMEOUT=300 docker import "$tarball" debian:bookworm >/dev/null
    DOCKER_TIMEOUT=30 docker tag debian:bookworm debian:bookworm-slim
    say "base images imported from $tarball"
  fi
fi

# --- 3. Images ---------------------------------------------------------------------
build() {  # build TAG DOCKERFILE CONTEXT LOG
  local t0=$SECONDS
  if ! DOCKER_BUILDKIT=1 DOCKER_TIMEOUT=2400 docker build --network host --progress plain \
    --label "$LABEL" -f "$2" -t "$1" "$3" >"$4" 2>&1; then
    tail -40 "$4" >&2
    fail "docker build -f $2 failed (last lines above)"
  fi
  say "built $1 in $((SECONDS - t0)) s: $(DOCKER_TIMEOUT=20 docker image inspect -f '{{.Size}}' "$1" |
    awk '{printf "%.0f MB", $1 / 1e6}')"
}
say "building $IMAGE (docker/Dockerfile)"
build "$IMAGE" docker/Dockerfile . "$WORK/build.log"
say "building $PROM_IMAGE (docker/prometheus.Dockerfile)"
build "$PROM_IMAGE" docker/prometheus.Dockerfile docker "$WORK/build-prometheus.log"

# --- 4. The topology -------------------------------------------------------------------
cli() {  # cli ADDR ARGS...: the image's dpnav CLI on the host's network
  DOCKER_TIMEOUT=60 docker run --rm --network host --entrypoint dpnav "$IMAGE" \
    --server "$1" --deadline-ms 10000 "${@:2}"
}
planners() { DOCKER_TIMEOUT=20 docker ps -q --filter "label=com.docker.compose.project=$PROJECT" \
  --filter "label=com.docker.compose.service=planner"; }
health() { DOCKER_TIMEOUT=20 docker inspect -f '{{if .State.Health}}{{.State.Health.Status}}{{else}}none{{end}}' "$1"; }
wait_healthy() {  # wait_healthy SECONDS CONTAINER...
  local until=$((SECONDS + $1)) c
  shift
  for c in "$@"; do
    until [ "$(health "$c")" = healthy ]; do
      [ $SECONDS -lt $until ] || fail "container $c not healthy in time (state $(health "$c"))"
      sleep 1
    done
  done
}
grpc_addr() { DOCKER_TIMEOUT=20 docker port "$1" 50051/tcp | grep -m1 '^127\.0\.0\.1:' ||
  fail "container $1 publishes no gRPC port on 127.0.0.1"; }

say "starting 3 planner replicas"
compose up -d --no-build planner >"$WORK/up.log" 2>&1 || { cat "$WORK/up.log" >&2; fail "compose up failed"; }
mapfile -t REPLICAS < <(planners)
[ ${#REPLICAS[@]} -eq 3 ] || fail "expected 3 planner containers, found ${#REPLICAS[@]}"
wait_healthy 120 "${REPLICAS[@]}"
ADDRS=()
for c in "${REPLICAS[@]}"; do ADDRS+=("$(grpc_addr "$c")"); done
say "3 replicas healthy at ${ADDRS[*]}"
# Published on loopback only: no port of the project on another address.
if DOCKER_TIMEOUT=20 docker ps --filter "label=com.docker.compose.project=$PROJECT" \
  --format '{{.Ports}}' | tr ',' '\n' | grep -E '[0-9]+->' | grep -vE '^ *127\.0\.0\.1:'; then
  fail "a port is published beyond 127.0.0.1 (above)"
fi

MAP_FILE=/usr/share/dpnav/maps/warehouse.json
MAP_ID=$(cli "${ADDRS[0]}" register "$MAP_FILE") || fail "register through ${ADDRS[0]} failed"
[[ "$MAP_ID" =~ ^[0-9a-zA-Z_-]+$ ]] || fail "register printed no map id: $MAP_ID"
say "map $MAP_ID registered through ${ADDRS[0]}"
plan_on() {  # plan_on ADDR: a path on the warehouse map through that replica
  local out
  out=$(cli "$1" plan --map "$MAP_ID" --from 1000,1000 --to 19000,11000) ||
    fail "plan through $1 failed: $out"
  grep -q '^# OK ' <<<"$out" || fail "plan through $1 gave no path: $(head -1 <<<"$out")"
  say "planned through $1: $(head -1 <<<"$out")"
}
plan_on "${ADDRS[1]}"
plan_on "${ADDRS[2]}"

# Load test (profile loadtest) with one replica killed a third of the way in.
say "loadtest: open loop at $RATE req/s for $DURATION s, killing one replica in the middle"
COMPOSE_TIMEOUT=$((DURATION + 180)) compose run --rm -T --no-deps \
  -e LOADTEST_RATE="$RATE" -e LOADTEST_DURATION="$DURATION" -e LOADTEST_REQUESTS=2000 \
  loadtest >"$WORK/loadtest.json" 2>"$WORK/loadtest.err" &
LOADTEST_PID=$!
until=$((SECONDS + 120))
until grep -q '^loadtest: --rate' "$WORK/loadtest.err" 2>/dev/null; do
  kill -0 "$LOADTEST_PID" 2>/dev/null || { cat "$WORK/loadtest.err" >&2; fail "the loadtest ended before its run"; }
  [ $SECONDS -lt $until ] || { cat "$WORK/loadtest.err" >&2; fail "the loadtest did not start its run in 120 s"; }
  sleep 0.2
done
sleep $((DURATION / 3))
VICTIM=${REPLICAS[1]}
DOCKER_TIMEOUT=30 docker kill "$VICTIM" >/dev/null
say "killed replica $VICTIM (SIGKILL) during the load"
if ! wait "$LOADTEST_PID"; then
  cat "$WORK/loadtest.err" >&2
  fail "the loadtest service failed"
fi
python3 - "$WORK/loadtest.json" "$RATE" "$DURATION" <<'EOF' || fail "loadtest report: see above"
import json, sys
r = json.load(open(sys.argv[1]))
rate, duration = float(sys.argv[2]), float(sys.argv[3])
print(f"check-compose: loadtest: {r['ok']} of {r['requests']} calls OK, errors {r['errors']}, "
      f"asked {r.get('asked_rps')} req/s, achieved {r.get('achieved_rps')}, "
      f"p50 {r['latency_us']['p50']} us, p99 {r['latency_us']['p99']} us")
errs = []
if r["errors"]:
    errs.append(f"failed calls: {r['errors']}")
if r["ok"] != r["requests"] or r["completed"] != r["requests"]:
    errs.append(f"{r['requests']} sent, {r['completed']} completed, {r['ok']} OK")
if r["requests"] < 0.5 * rate * duration:
    errs.append(f"only {r['requests']} calls sent at {rate} req/s for {duration} s")
for e in errs:
    print("check-compose: FAIL: " + e, file=sys.stderr)
sys.exit(1 if errs else 0)
EOF

# The killed replica, started again, serves the map from the shared store.
DOCKER_TIMEOUT=60 docker start "$VICTIM" >/dev/null
wait_healthy 120 "$VICTIM"
VICTIM_ADDR=$(grpc_addr "$VICTIM")
# Listed before any call could register it again: read from the store.
cli "$VICTIM_ADDR" maps | grep -q "^$MAP_ID " ||
  fail "the restarted replica at $VICTIM_ADDR does not hold map $MAP_ID"
plan_on "$VICTIM_ADDR"
say "the restarted replica serves map $MAP_ID from the shared store"

# Monitoring profile: Prometheus scrapes the replicas.
say "starting prometheus (profile monitoring)"
compose up -d --no-build --no-deps prometheus >"$WORK/up-prom.log" 2>&1 ||
  { cat "$WORK/up-prom.log" >&2; fail "compose up prometheus failed"; }
python3 - "$PROM_PORT" <<'EOF' || fail "prometheus did not scrape a planner"
import json, sys, time, urllib.parse, urllib.request
port = sys.argv[1]
query = 'dpnav_rpc_requests_total{job="dpnav-planner",method="PlanPath",code="OK"}'
url = f"http://127.0.0.1:{port}/api/v1/query?" + urllib.parse.urlencode({"query": query})
end, last = time.time() + 90, "no answer"
while time.time() < end:
    try:
        with urllib.request.urlopen(url, timeout=5) as resp:
            data = json.load(resp)
        series = data["data"]["result"]
        if series and float(series[0]["value"][1]) > 0:
            s = max(series, key=lambda x: float(x["value"][1]))
            print(f"check-compose: prometheus: replica {s['metric']['instance']} answered "
                  f"{float(s['value'][1]):.0f} PlanPath calls OK ({len(series)} scraped so far)")
            sys.exit(0)
        last = f"result {series}"
    except Exception as e:  # Not up yet.
        last = repr(e)
    time.sleep(2)
print(f"check-compose: prometheus at 127.0.0.1:{port}: {last}", file=sys.stderr)
sys.exit(1)
EOF

# Graceful stop: SIGTERM, every replica drains and exits 0 within its grace.
GRACE=30  # stop_grace_period in docker-compose.yml; Docker kills after it.
say "stopping the replicas with SIGTERM"
t0=$SECONDS
compose stop --timeout "$GRACE" planner >"$WORK/stop.log" 2>&1 || { cat "$WORK/stop.log" >&2; fail "compose stop failed"; }
took=$((SECONDS - t0))
for c in "${REPLICAS[@]}"; do
  state=$(DOCKER_TIMEOUT=20 docker inspect -f '{{.State.Status}} {{.State.ExitCode}} {{.State.OOMKilled}}' "$c")
  [ "$state" = "exited 0 false" ] || fail "replica $c after SIGTERM: $state (want exited 0)"
done
[ "$took" -lt "$GRACE" ] || fail "stopping took $took s, not within the $GRACE s grace"
say "all 3 replicas exited 0 after SIGTERM ($took s)"
say "all checks passed"
}

main "$@"
