#!/usr/bin/env python3
"""Full map preparation against scikit-image's skeletonize, on MovingAI maps (bench/README.md).

dpnav: `dpnav plan-batch --planner dp_plus --limit 1` prepares the map as the server does at
registration (inflate, raster, thinning + skeleton graph, corner visibility graph) and prints
prepare_ms, parts_ms and bytes_held as JSON on stderr; each map is prepared in `--reps` fresh
processes and the medians are taken (wall time of a single-threaded preparation).
skimage: `skimage.morphology.skeletonize` of the same free space (the map's passable cells:
'.', 'G', 'S'; one pixel per cell, as dpnav's raster at robot radius 0), CPU-time median of
`--reps`. Benchmark-only dependency (Debian): python3-skimage; run with /usr/bin/python3.

  /usr/bin/python3 bench/prep_full_reference.py --dpnav build/client/cli/dpnav [--reps 5]
      [--maps den520d AR0011SR ...] [--shared ../shared] [--baseline OTHER_DPNAV]

--baseline: a second dpnav binary (e.g. an older build), prepared in the same loop (the two
alternate, rep by rep); a second table gives its corner graph time beside --dpnav's, as a ratio.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

DEFAULT_MAPS = ["TheFrozenSea", "AR0011SR", "orz900d", "brc202d", "Berlin_1_256",
                "maze-128-128-2", "den520d"]


def read_movingai(path):
    import numpy as np
    with open(path) as f:
        lines = f.read().splitlines()
    at = lines.index("map")
    rows = lines[at + 1:]
    h = len(rows)
    w = max(len(r) for r in rows)
    free = np.zeros((h, w), dtype=bool)
    for y, r in enumerate(rows):
        free[y, :len(r)] = [c in ".GS" for c in r]
    return free


def scen_for(shared, name):
    d = os.path.join(shared, "maps", "movingai")
    for suffix in ("-random-1.scen", ".map.scen"):
        p = os.path.join(d, name + suffix)
        if os.path.exists(p):
            return p
    return None


def prepare_once(dpnav, map_path, scen_path):
    p = subprocess.run([dpnav, "plan-batch", "--map", map_path, "--scen", scen_path,
                        "--planner", "dp_plus", "--limit", "1"],
                       capture_output=True, text=True, check=True)
    return next(json.loads(l) for l in p.stderr.splitlines() if l.startswith("{"))


def dpnav_prepare(dpnav, map_path, scen_path, reps, baseline=None):
    """Medians for dpnav (and baseline, alternating with it rep by rep)."""
    runs, base_runs = [], []
    for _ in range(reps):
        if baseline:
            base_runs.append(prepare_once(baseline, map_path, scen_path))
        runs.append(prepare_once(dpnav, map_path, scen_path))
    out = summarize(runs)
    if baseline:
        out["baseline"] = summarize(base_runs)
    return out


def summarize(runs):
    med = lambda f: statistics.median(f(r) for r in runs)
    return {
        "prepare_ms": med(lambda r: r["prepare_ms"]),
        "parts": {k: med(lambda r, k=k: r["parts_ms"][k]) for k in runs[0]["parts_ms"]},
        "bytes_held": runs[0]["bytes_held"],
        "corner_graph_bytes": runs[0]["corner_graph_bytes"],
        "raster": runs[0]["raster"],
    }


def skimage_ms(free, reps):
    from skimage.morphology import skeletonize
    times = []
    for _ in range(reps):
        t = time.process_time()
        skeletonize(free)
        times.append((time.process_time() - t) * 1000.0)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dpnav", required=True)
    ap.add_argument("--shared", default=os.environ.get("DPNAV_SHARED_DIR", "../shared"))
    ap.add_argument("--maps", nargs="*", default=DEFAULT_MAPS)
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--baseline", help="a second dpnav binary to compare the corner graph with")
    args = ap.parse_args()
    try:
        import skimage
    except ImportError:
        print("skimage is absent (apt-get install -y python3-skimage; use /usr/bin/python3)",
              file=sys.stderr)
        return 1
    print(f"skimage {skimage.__version__}; medians of {args.reps}; ms")
    print("| map | raster | dpnav full preparation | inflate | raster | thinning + skeleton graph"
          " | corner graph | skimage skeletonize | preparation / skimage | without corner graph"
          " / skimage | held B/cell (corner graph) |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    versus = []
    for name in args.maps:
        map_path = os.path.join(args.shared, "maps", "movingai", name + ".map")
        scen = scen_for(args.shared, name)
        if not os.path.exists(map_path) or scen is None:
            print(f"skipping {name}: not in {args.shared}", file=sys.stderr)
            continue
        d = dpnav_prepare(args.dpnav, map_path, scen, args.reps, args.baseline)
        free = read_movingai(map_path)
        sk = skimage_ms(free, args.reps)
        w, h = d["raster"]
        cells = w * h
        pa = d["parts"]
        no_cg = d["prepare_ms"] - pa["corner_graph"]
        print(f"| {name} | {w}x{h} | {d['prepare_ms']:.1f} | {pa['inflate']:.2f} | "
              f"{pa['raster']:.2f} | {pa['skeleton']:.1f} | {pa['corner_graph']:.1f} | {sk:.1f} | "
              f"{d['prepare_ms'] / sk:.2f}x | {no_cg / sk:.2f}x | "
              f"{d['bytes_held'] / cells:.2f} ({d['corner_graph_bytes'] / cells:.2f}) |",
              flush=True)
        if args.baseline:
            b = d["baseline"]
            versus.append((name, b["parts"]["corner_graph"], pa["corner_graph"], b["prepare_ms"],
                           d["prepare_ms"]))
    if versus:
        print("\n| map | corner graph, baseline | corner graph | ratio | full preparation, "
              "baseline | full preparation | ratio |")
        print("|---|---:|---:|---:|---:|---:|---:|")
        for name, bcg, cg, bp, p in versus:
            ratio = f"{cg / bcg:.3f}" if bcg > 0 else "-"
            print(f"| {name} | {bcg:.1f} | {cg:.1f} | {ratio} | {bp:.1f} | {p:.1f} | "
                  f"{p / bp:.3f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
