#!/usr/bin/env bash
# bench/live_map_load.sh: planning while the map changes. One dpnav-server
# (defaults, loopback), one synthetic replay of examples/maps/warehouse.json,
# then RUNS rounds of two dpnav-loadtest runs alternating on that server: an
# open loop at RATE req/s for DURATION s, and the same with
# --update-every-ms EVERY (UpdateMap on the map meanwhile, block then clear of
# the default box). Prints each run's plan p50/p99 and the medians with their
# ratio (with updates / without), and the updates' own figures.
#
#   bench/live_map_load.sh [--build DIR] [--rate R] [--duration S] [--every MS] [--runs N]
#
# Everything runs under nice -n 19 (a shared machine).
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=$ROOT/build
RATE=200
DURATION=5
EVERY=100
RUNS=3
while [[ $# -gt 0 ]]; do
  case $1 in
    --build) BUILD=$2; shift 2 ;;
    --rate) RATE=$2; shift 2 ;;
    --duration) DURATION=$2; shift 2 ;;
    --every) EVERY=$2; shift 2 ;;
    --runs) RUNS=$2; shift 2 ;;
    *) echo "usage: $0 [--build DIR] [--rate R] [--duration S] [--every MS] [--runs N]" >&2; exit 2 ;;
  esac
done

LOADTEST=$BUILD/client/loadtest/dpnav-loadtest
OUT=$(mktemp -d)
SERVER_PID=
cleanup() {
  if [[ -n $SERVER_PID ]]; then kill "$SERVER_PID" 2>/dev/null || true; wait "$SERVER_PID" 2>/dev/null || true; fi
  rm -rf "$OUT"
}
trap cleanup EXIT

nice -n 19 "$BUILD/server/dpnav-server" --port 0 --port-file "$OUT/port" >"$OUT/server.log" 2>&1 &
SERVER_PID=$!
for _ in $(seq 100); do [[ -s $OUT/port ]] && break; sleep 0.1; done
TARGET=127.0.0.1:$(cat "$OUT/port")
nice -n 19 "$LOADTEST" synth --map "$ROOT/examples/maps/warehouse.json" --requests 2000 --seed 1 \
  --out "$OUT/w.replay" 2>/dev/null

for i in $(seq "$RUNS"); do
  nice -n 19 "$LOADTEST" run --target "$TARGET" --replay "$OUT/w.replay" --rate "$RATE" \
    --duration "$DURATION" --quiet --json "$OUT/base-$i.json" >/dev/null 2>&1
  nice -n 19 "$LOADTEST" run --target "$TARGET" --replay "$OUT/w.replay" --rate "$RATE" \
    --duration "$DURATION" --update-every-ms "$EVERY" --quiet --json "$OUT/upd-$i.json" \
    >/dev/null 2>&1
done

python3 - "$OUT" "$RUNS" <<'EOF'
import json, statistics, sys
out, runs = sys.argv[1], int(sys.argv[2])
def load(kind):
    return [json.load(open(f"{out}/{kind}-{i}.json")) for i in range(1, runs + 1)]
base, upd = load("base"), load("upd")
ms = lambda us: us / 1000
print("| run | plans | p50 ms | p99 ms | with updates: plans | p50 ms | p99 ms | updates (ok, new) | update p50 / p99 ms | plans during: p99 ms | outside: p99 ms |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for i, (b, u) in enumerate(zip(base, upd), 1):
    x = u["updates"]
    print(f"| {i} | {b['ok']}/{b['requests']} | {ms(b['latency_us']['p50']):.3f} | {ms(b['latency_us']['p99']):.3f} "
          f"| {u['ok']}/{u['requests']} | {ms(u['latency_us']['p50']):.3f} | {ms(u['latency_us']['p99']):.3f} "
          f"| {x['count']} ({x['ok']}, {x['new_versions']}) | {ms(x['latency_us']['p50']):.1f} / {ms(x['latency_us']['p99']):.1f} "
          f"| {ms(x['plan_latency_during_update_us']['p99']):.3f} | {ms(x['plan_latency_outside_update_us']['p99']):.3f} |")
med = lambda runs, q: statistics.median(r["latency_us"][q] for r in runs)
for q in ("p50", "p99"):
    print(f"median {q}: without {ms(med(base, q)):.3f} ms, with updates {ms(med(upd, q)):.3f} ms, "
          f"ratio {med(upd, q) / med(base, q):.3f}")
# Within the runs with updates: plans with an UpdateMap in flight against the others.
for q in ("p50", "p99"):
    d = statistics.median(r["updates"]["plan_latency_during_update_us"][q] for r in upd)
    o = statistics.median(r["updates"]["plan_latency_outside_update_us"][q] for r in upd)
    print(f"with updates, median {q}: during an update {ms(d):.3f} ms, outside {ms(o):.3f} ms, "
          f"ratio {d / o:.3f}")
EOF
