#!/usr/bin/env bash
# Installs dpnav's client package from a build tree into a prefix inside it,
# builds examples/consumer against it with find_package(dpnav), and runs the
# program against a real dpnav-server on loopback.
# Usage: consumer_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$2" && pwd)
work="$build/consumer-test"
rm -rf "$work"
mkdir -p "$work"

cmake --install "$build" --component client --prefix "$work/prefix" >"$work/install.log"
test -f "$work/prefix/lib/cmake/dpnav/dpnavConfig.cmake"
cmake -S "$src/examples/consumer" -B "$work/build" -G Ninja \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log"
cmake --build "$work/build" >"$work/build.log"

"$build/server/dpnav-server" --port 0 --port-file "$work/port" --workers 1 \
  >"$work/server.log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null || true; wait "$server" 2>/dev/null || true' EXIT
for _ in $(seq 1 300); do
  [ -s "$work/port" ] && break
  sleep 0.1
done
port=$(cat "$work/port")
out=$("$work/build/list_maps" "127.0.0.1:$port")
echo "$out"
[ "$(echo "$out" | head -n 1)" = "0 map(s)" ]
echo "consumer_test: OK (find_package(dpnav) from $work/prefix)"
