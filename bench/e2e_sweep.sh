#!/usr/bin/env bash
# bench/e2e_sweep.sh: the end-to-end throughput and latency benchmark. dpnav-loadtest
# against one dpnav-server: for each world and planner, the maximum
# throughput (closed loop), then open-loop runs at 25%, 50%, 80% and 100% of it,
# beside the empty RPC (Ping, closed loop, same concurrency) measured on the
# same server in the same run, right after the world's closed-loop run, and
# open loop at each planner's 80% rate (the latency floor at that rate). Also
# one Ping with via_pool (the empty RPC plus the planning pool's hop).
# Prints a markdown table: throughput, p50, p99, errors, and the CPU the
# server and the load generator each spent per request (on a shared machine
# the two compete for the same cores).
#
#   bench/e2e_sweep.sh [--build DIR] [--duration S] [--concurrency C]
#                      [--planners "dp_plus skeleton"] [--pin] [--workers N]
#                      [--server-flags "--queue 256 ..."]
#                      [--worlds "rect-230 den520d"]
#
# --worlds: paper worlds by name (rect-005 ... rect-230, the 5- to
# 230-obstacle worlds of ../shared/worlds/paper) and MovingAI maps by name
# (den520d, ... of ../shared/maps/movingai); default rect-230 and den520d.
# --pin: server on CPU 0, load generator on CPU 1 (taskset), instead of both
# on every core. Skips (exit 0) when ../shared (the maps) is absent.
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SHARED="${DPNAV_SHARED:-$REPO/../shared}"
BUILD="${BUILD_DIR:-$REPO/build}"  # BUILD_DIR: as bench/run_all.sh sets it.
DURATION=5
CONCURRENCY=16
PLANNERS="dp_plus skeleton"
PIN=0
WORKERS=0
SERVER_FLAGS=""
WORLDS="rect-230 den520d"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) BUILD="$(cd "$2" && pwd)"; shift 2 ;;
    --duration) DURATION="$2"; shift 2 ;;
    --concurrency) CONCURRENCY="$2"; shift 2 ;;
    --planners) PLANNERS="$2"; shift 2 ;;
    --pin) PIN=1; shift ;;
    --workers) WORKERS="$2"; shift 2 ;;
    --server-flags) SERVER_FLAGS="$2"; shift 2 ;;
    --worlds) WORLDS="$2"; shift 2 ;;
    -h|--help) sed -n '2,22p' "$0"; exit 0 ;;
    *) echo "e2e_sweep.sh: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done

# world_file NAME: the map file of a world name.
world_file() {
  case "$1" in
    rect-*) echo "$SHARED/worlds/paper/$1-s2026.json" ;;
    *) echo "$SHARED/maps/movingai/$1.map" ;;
  esac
}
if [[ ! -d "$SHARED/worlds/paper" || ! -d "$SHARED/maps/movingai" ]]; then
  echo "e2e_sweep.sh: skipping: $SHARED (paper worlds and MovingAI maps) is absent"
  exit 0
fi
for world in $WORLDS; do
  [[ -f "$(world_file "$world")" ]] || { echo "e2e_sweep.sh: no map for world $world: $(world_file "$world")" >&2; exit 2; }
done
FIRST_WORLD="${WORLDS%% *}"
SERVER="$BUILD/server/dpnav-server"
LOADTEST="$BUILD/client/loadtest/dpnav-loadtest"
for b in "$SERVER" "$LOADTEST"; do
  [[ -x "$b" ]] || { echo "e2e_sweep.sh: $b not built (cmake --build $BUILD --target dpnav-server dpnav-loadtest)" >&2; exit 1; }
done

WORK="$(mktemp -d /tmp/dpnav-e2e.XXXXXX)"
SERVER_PID=""
cleanup() {
  if [[ -n "$SERVER_PID" ]]; then kill "$SERVER_PID" 2>/dev/null || true; wait "$SERVER_PID" 2>/dev/null || true; fi
  rm -rf "$WORK"
}
trap cleanup EXIT

SERVER_PIN=(); CLIENT_PIN=()
if [[ $PIN == 1 ]]; then SERVER_PIN=(taskset -c 0); CLIENT_PIN=(taskset -c 1); fi
TICK="$(getconf CLK_TCK)"

# shellcheck disable=SC2086  # SERVER_FLAGS: several flags on purpose.
"${SERVER_PIN[@]}" "$SERVER" --port 0 --port-file "$WORK/port" --workers "$WORKERS" \
  --log-level warn $SERVER_FLAGS > "$WORK/server.log" 2>&1 &
SERVER_PID=$!
for _ in $(seq 100); do [[ -s "$WORK/port" ]] && break; sleep 0.1; done
[[ -s "$WORK/port" ]] || { echo "e2e_sweep.sh: the server did not start:" >&2; cat "$WORK/server.log" >&2; exit 1; }
TARGET="127.0.0.1:$(cat "$WORK/port")"

server_ticks() { awk '{print $14 + $15}' "/proc/$SERVER_PID/stat"; }

# run NAME WORLD PLANNER LOAD REPLAY loadtest-flags...: one measured run,
# appended to $WORK/runs.tsv as NAME WORLD PLANNER LOAD JSON SERVER_CPU_S.
run() {
  local name="$1" world="$2" planner="$3" load="$4" replay="$5"; shift 5
  local t0 t1
  t0="$(server_ticks)"
  "${CLIENT_PIN[@]}" "$LOADTEST" run --target "$TARGET" --replay "$replay" --quiet \
    --duration "$DURATION" --json "$WORK/$name.json" "$@" > "$WORK/$name.txt" 2>&1 ||
    { echo "e2e_sweep.sh: run $name failed:" >&2; cat "$WORK/$name.txt" >&2; exit 1; }
  t1="$(server_ticks)"
  printf '%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$world" "$planner" "$load" "$WORK/$name.json" \
    "$(awk -v a="$t0" -v b="$t1" -v t="$TICK" 'BEGIN { print (b - a) / t }')" >> "$WORK/runs.tsv"
}

max_rps() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["throughput_rps"])' "$1"; }

: > "$WORK/runs.tsv"
for world in $WORLDS; do
  map="$(world_file "$world")"
  for planner in $PLANNERS; do
    replay="$WORK/$world-$planner.replay"
    "$LOADTEST" synth --map "$map" --requests 2000 --seed 1 --planner "$planner" \
      --out "$replay" 2> /dev/null
    # Unmeasured warm-up: registers and prepares the map, warms the caches.
    "${CLIENT_PIN[@]}" "$LOADTEST" run --target "$TARGET" --replay "$replay" --quiet \
      --concurrency "$CONCURRENCY" --duration 1 > /dev/null 2>&1
    run "$world-$planner-max" "$world" "$planner" "max (closed, c=$CONCURRENCY)" "$replay" \
      --concurrency "$CONCURRENCY"
    if [[ $planner == "${PLANNERS%% *}" ]]; then
      run "$world-ping" "$world" "Ping" "max (closed, c=$CONCURRENCY)" "$replay" \
        --concurrency "$CONCURRENCY" --empty
    fi
    top="$(max_rps "$WORK/$world-$planner-max.json")"
    for pct in 25 50 80 100; do
      rate="$(python3 -c "print(max(1.0, round($top * $pct / 100, 1)))")"
      run "$world-$planner-$pct" "$world" "$planner" "$pct% (open, $rate/s)" "$replay" \
        --rate "$rate"
      # The floor for the latency target: the empty RPC at the same rate.
      if [[ $pct == 80 ]]; then
        run "$world-$planner-ping-80" "$world" "Ping" "$planner's 80% rate (open, $rate/s)" \
          "$replay" --rate "$rate" --empty
      fi
    done
  done
done
run "ping-via-pool" "-" "Ping via_pool" "max (closed, c=$CONCURRENCY)" "$WORK/$FIRST_WORLD-${PLANNERS%% *}.replay" \
  --concurrency "$CONCURRENCY" --empty --ping-via-pool

CONFIG="server and load generator on all $(nproc) cores"
[[ $PIN == 1 ]] && CONFIG="server pinned to CPU 0, load generator to CPU 1"
python3 - "$WORK/runs.tsv" "$CONFIG" "$DURATION" "$WORLDS" <<'PY'
import json, sys
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1]) if l.strip()]
config, duration, worlds = sys.argv[2], sys.argv[3], sys.argv[4].split()
print(f"Config: {config}; {duration} s per run.\n")
print("| world | call | load | throughput | p50 | p99 | errors | server CPU/req | client CPU/req |")
print("|---|---|---|---:|---:|---:|---:|---:|---:|")
res = {}
for name, world, planner, load, path, server_cpu in rows:
    j = json.load(open(path))
    n = max(1, j["completed"])
    errs = j["completed"] - j["ok"]
    err_text = str(errs) if errs == 0 else f'{errs} ({", ".join(f"{k} {v}" for k, v in j["errors"].items())})'
    plan = ""
    if "server_plan_us" in j:
        plan = f' (plan {j["server_plan_us"]["mean"]:.0f})'
    print(f'| {world} | {planner} | {load} | {j["throughput_rps"]:.0f} req/s | '
          f'{j["latency_us"]["p50"] / 1e3:.2f} ms | {j["latency_us"]["p99"] / 1e3:.2f} ms | {err_text} | '
          f'{float(server_cpu) * 1e6 / n:.0f} us{plan} | {j["client_cpu_us_per_request"]:.0f} us |')
    res[name] = (j, float(server_cpu))
print()
for world in worlds:
    ping = res.get(f"{world}-ping")
    if not ping:
        continue
    for key in sorted(k for k in res if k.startswith(world) and k.endswith("-max")):
        planner = key[len(world) + 1:-4]
        j, _ = res[key]
        ratio = j["throughput_rps"] / ping[0]["throughput_rps"]
        p99_80 = res[f"{world}-{planner}-80"][0]["latency_us"]["p99"] / 1e3
        floor = res.get(f"{world}-{planner}-ping-80")
        floor_text = ""
        if floor:
            floor_text = f"; Ping at the same rate: p99 {floor[0]['latency_us']['p99'] / 1e3:.2f} ms"
        print(f"- {world} {planner}: PlanPath / Ping throughput {ratio:.3f} "
              f"(target >= 0.5: {'met' if ratio >= 0.5 else 'NOT met'}); p99 at 80% {p99_80:.2f} ms "
              f"(target <= 2 ms: {'met' if p99_80 <= 2 else 'NOT met'}){floor_text}")
PY
