#!/usr/bin/env bash
# Makes the README's pictures under docs/figures/, in the spirit of the
# paper's Figs. 3 to 7: the thinning steps, the skeleton graph, the initial
# (skeleton) path and its improvement by DP, on a paper world and on the ROS
# warehouse map. Each picture is an SVG (and a PNG when rsvg-convert, Debian
# librsvg2-bin, is installed); docs/figures/README.md lists them with the
# lengths measured (written by scripts/figures_index.py).
#
# The input maps come from ../shared (not part of the repository); the
# pictures are checked in so readers need neither.
#
# Usage: bash scripts/make-figures.sh
#   env: BUILD_DIR (default build), DPNAV (a built dpnav binary: skips the
#        build), SHARED_DIR (default ../shared), OUT_DIR (default docs/figures),
#        NO_PNG=1 (SVG only)
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD=${BUILD_DIR:-build}
SHARED=${SHARED_DIR:-../shared}
OUT=${OUT_DIR:-docs/figures}
MAX_BYTES=$((2 * 1024 * 1024))

PAPER_WORLD="$SHARED/worlds/paper/rect-020-s2026.json"
PAPER_SCEN="$SHARED/worlds/paper/rect-020-s2026.scen"
PAPER_ID=${PAPER_ID:-1}
WAREHOUSE="$SHARED/maps/ros/warehouse.yaml"
WAREHOUSE_SCEN="$SHARED/maps/ros/warehouse.scen"
WAREHOUSE_ID=${WAREHOUSE_ID:-0}
# The thinning steps use a coarse raster (50 mm cells, 260 x 200) so that 10
# and 20 iterations visibly eat into the free space, as in the paper's Fig. 3.
THIN_RES=${THIN_RES:-50}

for f in "$PAPER_WORLD" "$PAPER_SCEN" "$WAREHOUSE" "$WAREHOUSE_SCEN"; do
  if [ ! -f "$f" ]; then
    echo "make-figures: $f is missing (set SHARED_DIR to the shared/ folder)" >&2
    exit 1
  fi
done

if [ -z "${DPNAV:-}" ]; then
  cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
  cmake --build "$BUILD" -j2 --target dpnav
  DPNAV="$BUILD/client/cli/dpnav"
fi

PNG=1
if [ "${NO_PNG:-0}" = 1 ]; then
  PNG=0
elif ! command -v rsvg-convert >/dev/null 2>&1; then
  echo "make-figures: rsvg-convert not found (Debian librsvg2-bin): SVG only" >&2
  PNG=0
fi

mkdir -p "$OUT"
INDEX="$OUT/figures.jsonl"
: >"$INDEX"

# render NAME CAPTION -- dpnav render flags...
render() {
  local name=$1 caption=$2
  shift 2
  local args=(--out "$OUT/$name.svg")
  if [ "$PNG" = 1 ]; then args+=(--png "$OUT/$name.png"); fi
  echo "make-figures: $name" >&2
  local line
  line=$("$DPNAV" render "$@" "${args[@]}")
  python3 -c 'import json,sys; d=json.loads(sys.argv[1]); d["name"]=sys.argv[2]; d["caption"]=sys.argv[3]; print(json.dumps(d))' \
    "$line" "$name" "$caption" >>"$INDEX"
}

# Paper world, 20 obstacles (the paper's 13 x 10 m plane, millimetres).
render paper-fig3a-raster "Fig. 3(a): the map's free space as the thinning algorithm's input raster" \
  --map "$PAPER_WORLD" --raster-resolution "$THIN_RES" --thinning 0 --no-skeleton
render paper-fig3b-thinning-10 "Fig. 3(b): after 10 Zhang-Suen iterations" \
  --map "$PAPER_WORLD" --raster-resolution "$THIN_RES" --thinning 10 --no-skeleton
render paper-fig3c-thinning-20 "Fig. 3(c): after 20 Zhang-Suen iterations" \
  --map "$PAPER_WORLD" --raster-resolution "$THIN_RES" --thinning 20 --no-skeleton
render paper-fig3d-skeleton "Fig. 3(d): the final skeleton and the skeleton graph built on it" \
  --map "$PAPER_WORLD" --raster-resolution "$THIN_RES" --thinning final
render paper-fig4-initial-path "Fig. 4: the initial path, Dijkstra on the skeleton graph (default raster)" \
  --map "$PAPER_WORLD" --scen "$PAPER_SCEN" --id "$PAPER_ID" --planner skeleton
render paper-fig7-improvement "Fig. 7: the initial path improved by the paper's DP (iterations fading in), dpnav's dp_plus, and the exact shortest path (visibility graph) underneath" \
  --map "$PAPER_WORLD" --scen "$PAPER_SCEN" --id "$PAPER_ID" --planner visibility,dp,dp_plus \
  --iterations

# The ROS warehouse (nav2_bringup, 1006 x 1674 cells of 3 cm; metres, y up).
render warehouse-thinning-20 "ROS warehouse: the free space after 20 Zhang-Suen iterations" \
  --map "$WAREHOUSE" --thinning 20 --no-skeleton
render warehouse-skeleton "ROS warehouse: the skeleton graph" \
  --map "$WAREHOUSE"
render warehouse-improvement "ROS warehouse: the initial path, the DP iterations, dp, dp_plus and the exact shortest path underneath" \
  --map "$WAREHOUSE" --scen "$WAREHOUSE_SCEN" --id "$WAREHOUSE_ID" --no-vertices \
  --planner visibility,dp,dp_plus --iterations

python3 scripts/figures_index.py "$INDEX" "$OUT/README.md" --max-bytes "$MAX_BYTES"
rm -f "$INDEX"
echo "make-figures: wrote $OUT/README.md" >&2
