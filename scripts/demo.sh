#!/usr/bin/env bash
# The main job end to end: build, start dpnav-server on loopback with a fresh
# map store, register the bundled example map, plan a path over gRPC, print it,
# and stop the server gracefully.
# Usage: bash scripts/demo.sh   (after scripts/install-deps.sh)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/compiler-cache.sh
BUILD=${BUILD_DIR:-build}
MAP=${MAP:-examples/maps/warehouse.json}
FROM=${FROM:-1000,1000}
TO=${TO:-19000,11000}

cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDPNAV_BUILD_TESTS=OFF -DDPNAV_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$BUILD" -j "$(nproc)" --target dpnav-server dpnav

STORE=$(mktemp -d)
PORT_FILE="$STORE/port"
"$BUILD/server/dpnav-server" --port 0 --port-file "$PORT_FILE" --map-store "$STORE/maps" &
SERVER_PID=$!
trap 'kill -TERM $SERVER_PID 2>/dev/null || true; wait $SERVER_PID 2>/dev/null || true; rm -rf "$STORE"' EXIT

for _ in $(seq 1 100); do [ -s "$PORT_FILE" ] && break; sleep 0.1; done
ADDR="127.0.0.1:$(cat "$PORT_FILE")"
for _ in $(seq 1 100); do "$BUILD/client/cli/dpnav" --server "$ADDR" health >/dev/null 2>&1 && break; sleep 0.1; done

echo "server listening on $ADDR"
MAP_ID=$("$BUILD/client/cli/dpnav" --server "$ADDR" register "$MAP")
echo "registered $MAP as $MAP_ID"
echo "planning $FROM -> $TO with dp_plus:"
"$BUILD/client/cli/dpnav" --server "$ADDR" plan --map "$MAP_ID" --from "$FROM" --to "$TO" --json
