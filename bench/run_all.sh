#!/usr/bin/env bash
# Runs every dpnav benchmark and writes bench/REPORT.md.
#
#   bench/run_all.sh [--quick] [--build-dir DIR] [--out FILE] [--no-build] [--only PARTS]
#
#   --quick       few repetitions and short minimum times (7.5 minutes of runs
#                 measured at load average 15-20 on 2 cores, plus the build)
#   --build-dir   build directory (default build-bench; RelWithDebInfo, Ninja)
#   --out         the report (default bench/REPORT.md; the plot goes beside it)
#   --no-build    use the binaries already in the build directory
#   --only PARTS  comma-separated subset of: preparation,reference,queries,scaling,
#                 memory,e2e,overload (default: all)
#
# Parts: 1 preparation (bench/thinning_benchmark) and the skimage / OpenCV
# reference thinning (bench/prep_reference.py, if it and python3-skimage /
# python3-opencv are there), 2 per-query (bench/planner_benchmark), 3 scaling
# (bench/scaling_benchmark + bench/plot_scaling.py -> scaling.svg, or
# scaling-quick.svg with --quick; beside the report),
# 4 end to end (bench/e2e_sweep.sh, if present), 5 memory
# (bench/memory_benchmark), overload (bench/overload*.sh, if present).
# A part whose data (../shared) or reference package is missing is skipped
# with a message, in the terminal and in the report. Builds only the bench
# targets (and the server and load tester for the end-to-end part), -j2.
# Results (JSON, logs) go to <build-dir>/bench-results/<UTC time>/.
set -u -o pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build-bench"
OUT="$ROOT/bench/REPORT.md"
QUICK=0
DO_BUILD=1
ONLY="preparation,reference,queries,scaling,memory,e2e,overload"

while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) QUICK=1 ;;
    --build-dir) BUILD="$(realpath -m "$2")"; shift ;;
    --out) OUT="$(realpath -m "$2")"; shift ;;
    --no-build) DO_BUILD=0 ;;
    --only) ONLY="$2"; shift ;;
    -h|--help) awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0"; exit 0 ;;
    *) echo "run_all.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
  shift
done

want() { [[ ",$ONLY," == *",$1,"* ]]; }

RESULTS="$BUILD/bench-results/$(date -u +%Y%m%dT%H%M%SZ)"
mkdir -p "$RESULTS"
: > "$RESULTS/skipped.txt"
: > "$RESULTS/commands.log"
BIN="$BUILD/bench"
PY="${PYTHON:-$(command -v /usr/bin/python3 || command -v python3)}"  # Debian python: sees python3-matplotlib etc.
SHARED="${DPNAV_SHARED_DIR:-$(dirname "$ROOT")/shared}"

skip() {  # skip PART REASON
  echo "run_all.sh: skipping $1: $2" >&2
  echo "$1: $2" >> "$RESULTS/skipped.txt"
}

# run NAME TIMEOUT CMD...: runs CMD with stdout+stderr in $RESULTS/NAME.log,
# records status and duration in commands.log.
run() {
  local name="$1" limit="$2"; shift 2
  local t0=$SECONDS rc
  echo "run_all.sh: [$name] $*" >&2
  timeout "$limit" "$@" > "$RESULTS/$name.log" 2>&1
  rc=$?
  printf '%3d %5ds  %s\n' "$rc" $((SECONDS - t0)) "${*/#$ROOT\//}" >> "$RESULTS/commands.log"
  [[ $rc -eq 0 ]] || echo "run_all.sh: [$name] failed with status $rc (see $RESULTS/$name.log)" >&2
  return $rc
}

# run_md NAME TIMEOUT CMD...: as run, but stdout (the script's markdown) goes
# to $RESULTS/NAME.out and only stderr to NAME.log.
run_md() {
  local name="$1" limit="$2"; shift 2
  local t0=$SECONDS rc
  echo "run_all.sh: [$name] $*" >&2
  timeout "$limit" "$@" > "$RESULTS/$name.out" 2> "$RESULTS/$name.log"
  rc=$?
  printf '%3d %5ds  %s\n' "$rc" $((SECONDS - t0)) "${*/#$ROOT\//}" >> "$RESULTS/commands.log"
  if [[ $rc -ne 0 ]]; then
    echo "run_all.sh: [$name] failed with status $rc (see $RESULTS/$name.log)" >&2
    { echo; echo "(exit status $rc; stderr, last lines:)"; tail -20 "$RESULTS/$name.log"; } \
      >> "$RESULTS/$name.out"
  fi
  return $rc
}

# Machine, date and commit, before the load of our own runs.
{
  echo "date:        $(date -u '+%Y-%m-%d %H:%M:%S UTC')"
  echo "commit:      $(git -C "$ROOT" rev-parse --short=12 HEAD 2>/dev/null || echo unknown)$( \
    [[ -n "$(git -C "$ROOT" status --porcelain --untracked-files=no 2>/dev/null)" ]] && \
    echo ' (work tree has uncommitted changes)')"
  echo "mode:        $([[ $QUICK -eq 1 ]] && echo quick || echo full)"
  echo "cpu:         $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')"
  echo "nproc:       $(nproc)"
  echo "load start:  $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "kernel:      $(uname -sr)"
  echo "compiler:    $(c++ --version 2>/dev/null | head -1)"
  echo "build:       RelWithDebInfo, $BUILD"
} > "$RESULTS/machine.txt"

if [[ $QUICK -eq 1 ]]; then
  PREP_FLAGS=(--benchmark_min_time=0.05)
  QUERY_FLAGS=(--benchmark_min_time=0.1)
  SCALE_FLAGS=(--benchmark_min_time=0.05)
  STEP_LIMIT=600
else
  PREP_FLAGS=(--benchmark_repetitions=5 --benchmark_report_aggregates_only=true)
  QUERY_FLAGS=(--benchmark_min_time=0.3 --benchmark_repetitions=3
               --benchmark_report_aggregates_only=true)
  SCALE_FLAGS=(--benchmark_min_time=0.2 --benchmark_repetitions=3
               --benchmark_report_aggregates_only=true)
  STEP_LIMIT=3600
fi

E2E_SCRIPT="$ROOT/bench/e2e_sweep.sh"
OVERLOAD_SCRIPT="$(ls "$ROOT"/bench/overload*.sh 2>/dev/null | head -1)"
REFERENCE_SCRIPT="$(ls "$ROOT"/bench/prep_reference.py 2>/dev/null)"

if [[ $DO_BUILD -eq 1 ]]; then
  targets=(thinning_benchmark planner_benchmark scaling_benchmark memory_benchmark)
  if { want e2e && [[ -f "$E2E_SCRIPT" ]]; } || { want overload && [[ -n "$OVERLOAD_SCRIPT" ]]; }; then
    targets+=(dpnav-server dpnav-loadtest)
  fi
  launcher=()
  command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  if [[ ! -f "$BUILD/CMakeCache.txt" ]]; then
    run configure 600 cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      "${launcher[@]}" || { echo "run_all.sh: cmake failed" >&2; exit 1; }
  fi
  run build 3600 cmake --build "$BUILD" -j2 --target "${targets[@]}" ||
    { echo "run_all.sh: build failed (see $RESULTS/build.log)" >&2; exit 1; }
fi

# SCRIPT_ARGS for another engineer's script, from the options its source
# mentions (never run it just to ask): the build directory and quick mode.
# BUILD_DIR is also in its environment.
script_args() {
  local help
  help="$(cat "$1")"
  SCRIPT_ARGS=()
  if [[ "$help" == *--build-dir* ]]; then SCRIPT_ARGS+=(--build-dir "$BUILD")
  elif [[ "$help" == *"--build "* || "$help" == *"--build)"* ]]; then SCRIPT_ARGS+=(--build "$BUILD"); fi
  # Quick mode: the script's own --quick, else shorter runs if it has --duration.
  if [[ $QUICK -eq 1 && "$help" != *--quick* && "$help" == *--duration* ]]; then
    SCRIPT_ARGS+=(--duration 2)
  fi
  [[ $QUICK -eq 1 && "$help" == *--quick* ]] && SCRIPT_ARGS+=(--quick)
  return 0
}

have_shared() { [[ -d "$SHARED/maps" && -d "$SHARED/worlds" ]]; }
have_shared || skip "shared" "$SHARED is absent: benchmarks run only their generated maps"

bench() {  # bench NAME BINARY FLAGS...: Google Benchmark with JSON output
  local name="$1" exe="$2"; shift 2
  if [[ ! -x "$BIN/$exe" ]]; then
    skip "$name" "$BIN/$exe is not built"
    return 1
  fi
  run "$name" "$STEP_LIMIT" "$BIN/$exe" --benchmark_out="$RESULTS/$name.json" \
    --benchmark_out_format=json "$@"
}

if want preparation; then bench thinning thinning_benchmark "${PREP_FLAGS[@]}"; fi

# bench/prep_reference.py runs the thinning benchmark itself (dumping the very
# rasters it thins) and times skimage and OpenCV on them: a table of ratios
# measured in one run.
if want reference; then
  if [[ -z "$REFERENCE_SCRIPT" ]]; then
    skip reference "no bench/prep_reference.py script (skimage / OpenCV thinning)"
  elif ! "$PY" -c 'import skimage, cv2' 2> /dev/null; then
    skip reference "python3-skimage or python3-opencv is not installed (for $PY)"
  elif ! have_shared; then
    skip reference "$SHARED is absent"
  elif [[ ! -x "$BIN/thinning_benchmark" ]]; then
    skip reference "$BIN/thinning_benchmark is not built"
  else
    ref_args=(--bench "$BIN/thinning_benchmark" --json "$RESULTS/reference.json")
    # Quick: 2 dpnav repetitions (Google Benchmark gives medians from 2 on), 1 of
    # skimage, OpenCV (seconds per raster) only up to 1.5M pixels.
    if [[ $QUICK -eq 1 ]]; then
      ref_args+=(--reps 2 --opencv-max-pixels 1.5e6)
      grep -q -- '--ref-reps' "$REFERENCE_SCRIPT" && ref_args+=(--ref-reps 1)
    fi
    run_md reference "$STEP_LIMIT" "$PY" "$REFERENCE_SCRIPT" "${ref_args[@]}"
  fi
fi

if want queries; then bench planner planner_benchmark "${QUERY_FLAGS[@]}"; fi

# Quick runs draw their own plot, so the committed full-run plot stays in
# step with the figures in bench/README.md.
PLOT="$(dirname "$OUT")/scaling$([[ $QUICK -eq 1 ]] && echo -quick).svg"
if want scaling; then
  if bench scaling scaling_benchmark "${SCALE_FLAGS[@]}"; then
    if "$PY" -c 'import matplotlib' 2> /dev/null; then
      run plot 120 "$PY" "$ROOT/bench/plot_scaling.py" "$RESULTS/scaling.json" "$PLOT"
    else
      skip plot "python3-matplotlib is not installed (apt-get install -y python3-matplotlib)"
    fi
  fi
fi

if want e2e; then
  if [[ ! -f "$E2E_SCRIPT" ]]; then
    skip e2e "bench/e2e_sweep.sh is not there"
  elif ! have_shared; then
    skip e2e "$SHARED is absent"
  else
    script_args "$E2E_SCRIPT"
    e2e_args=("${SCRIPT_ARGS[@]}")
    run_md e2e "$STEP_LIMIT" env BUILD_DIR="$BUILD" bash "$E2E_SCRIPT" "${e2e_args[@]}"
  fi
fi

if want memory; then bench memory memory_benchmark; fi

if want overload; then
  if [[ -z "$OVERLOAD_SCRIPT" ]]; then
    skip overload "no bench/overload*.sh script"
  else
    script_args "$OVERLOAD_SCRIPT"
    ov_args=("${SCRIPT_ARGS[@]}")
    run_md overload "$STEP_LIMIT" env BUILD_DIR="$BUILD" bash "$OVERLOAD_SCRIPT" "${ov_args[@]}"
  fi
fi

"$PY" "$ROOT/bench/make_report.py" --results "$RESULTS" --out "$OUT" \
  --mode "$([[ $QUICK -eq 1 ]] && echo quick || echo full)" --plot "$(basename "$PLOT")"
echo "run_all.sh: results in $RESULTS" >&2
