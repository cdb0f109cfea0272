#!/usr/bin/env python3
"""Map preparation against the thinning references, in one run (bench/README.md, first section).

Runs build-*/bench/thinning_benchmark (dpnav: rasterise + thin + skeleton graph, and
thinning alone) with DPNAV_DUMP_RASTERS so that it writes the very rasters it thins,
then times scikit-image `skeletonize` and OpenCV `cv2.ximgproc.thinning` (Zhang-Suen)
on those rasters, and prints a Markdown table of CPU-time medians and ratios.

Benchmark-only dependencies (Debian): python3-skimage, python3-opencv. They are never
linked into dpnav. Use Debian's interpreter (/usr/bin/python3) where another python3
comes first on PATH.

  /usr/bin/python3 bench/prep_reference.py --bench build/bench/thinning_benchmark
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

DEFAULT_RASTERS = [
    "rect-005-s2026/10mm", "rect-230-s2026/10mm", "rect-005-s2026/5mm", "rect-230-s2026/5mm",
    "open-1024", "maze-1024", "den520d", "maze-128-128-2", "AR0011SR", "TheFrozenSea",
    "ros-warehouse", "ros-aws-warehouse",
]


def read_pgm(path):
    import numpy as np
    with open(path, "rb") as f:
        data = f.read()
    # Header: P5\n<w> <h>\n255\n (as the benchmark writes it).
    parts = data.split(b"\n", 3)
    if parts[0] != b"P5":
        raise ValueError(f"{path}: not a binary PGM")
    w, h = (int(v) for v in parts[1].split())
    return np.frombuffer(parts[3], dtype=np.uint8, count=w * h).reshape(h, w)


def cpu_median_ms(fn, reps):
    times = []
    for _ in range(reps):
        t = time.process_time()
        fn()
        times.append((time.process_time() - t) * 1000.0)
    return statistics.median(times)


def run_dpnav(bench, names, reps, dump_dir):
    alt = "|".join(names)  # Raster names hold no regex metacharacters.
    cmd = [bench, f"--benchmark_filter=^(Prepare|Thin)/({alt})$",
           f"--benchmark_repetitions={reps}", "--benchmark_report_aggregates_only=true",
           "--benchmark_format=json"]
    env = dict(os.environ, DPNAV_DUMP_RASTERS=dump_dir)
    out = subprocess.run(cmd, env=env, check=True, capture_output=True, text=True).stdout
    res = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        kind, name = b["run_name"].split("/", 1)
        scale = {"ms": 1.0, "us": 1e-3, "ns": 1e-6, "s": 1e3}[b["time_unit"]]
        res.setdefault(name, {})[kind] = b["cpu_time"] * scale
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bench", default="build/bench/thinning_benchmark")
    ap.add_argument("--rasters", nargs="*", default=DEFAULT_RASTERS)
    ap.add_argument("--baseline-bench", help="a second thinning_benchmark (e.g. an older "
                    "build) timed in the same run, shown as 'dpnav before'")
    ap.add_argument("--reps", type=int, default=5, help="dpnav repetitions")
    ap.add_argument("--ref-reps", type=int, default=3, help="skimage repetitions")
    ap.add_argument("--opencv-reps", type=int, default=1)
    ap.add_argument("--opencv-max-pixels", type=float, default=6e6,
                    help="skip OpenCV above this raster size (it takes ~45 s at 5 mm)")
    ap.add_argument("--json", help="also write the figures here")
    args = ap.parse_args()

    import cv2
    import numpy as np
    import skimage
    from skimage.morphology import skeletonize

    with tempfile.TemporaryDirectory(prefix="dpnav-rasters-") as d:
        dp = run_dpnav(args.bench, args.rasters, args.reps, d)
        base = {}
        if args.baseline_bench:
            with tempfile.TemporaryDirectory(prefix="dpnav-rasters-base-") as d2:
                base = run_dpnav(args.baseline_bench, args.rasters, args.reps, d2)
        rows = []
        for name in args.rasters:
            path = os.path.join(d, name.replace("/", "_") + ".pgm")
            if name not in dp or not os.path.exists(path):
                print(f"skipped {name}: not run (../shared absent?)", file=sys.stderr)
                continue
            img = read_pgm(path)
            fg = img > 0
            sk = cpu_median_ms(lambda: skeletonize(fg), args.ref_reps)
            cv = None
            if img.size <= args.opencv_max_pixels:
                cv = cpu_median_ms(
                    lambda: cv2.ximgproc.thinning(img, thinningType=cv2.ximgproc.THINNING_ZHANGSUEN),
                    args.opencv_reps)
            rows.append(dict(raster=name, width=img.shape[1], height=img.shape[0],
                             prepare_ms=dp[name].get("Prepare"), thin_ms=dp[name].get("Thin"),
                             before_prepare_ms=base.get(name, {}).get("Prepare"),
                             skimage_ms=sk, opencv_ms=cv))
            print(f"{name}: done", file=sys.stderr)

    def f(v):
        return "-" if v is None else (f"{v:.3g}" if v < 10 else f"{v:.0f}")

    print(f"skimage {skimage.__version__}, OpenCV {cv2.__version__}, numpy {np.__version__}; "
          f"CPU-time medians in ms (dpnav {args.reps} reps, skimage {args.ref_reps}, "
          f"OpenCV {args.opencv_reps})\n")
    b = bool(args.baseline_bench)
    print("| raster | size | " + ("dpnav before | skimage / before | " if b else "") +
          "dpnav preparation | dpnav thinning | skimage skeletonize | OpenCV Zhang-Suen | "
          "skimage / dpnav | OpenCV / dpnav | 10x met |")
    print("|---|---|" + ("---:|---:|" if b else "") + "---:|---:|---:|---:|---:|---:|---|")

    def ratio(num, den):
        return "-" if num is None or not den else f"{num / den:.1f}x"

    for r in rows:
        met = "yes" if r["prepare_ms"] and r["skimage_ms"] / r["prepare_ms"] >= 10 else "no"
        before = (f"{f(r['before_prepare_ms'])} | "
                  f"{ratio(r['skimage_ms'], r['before_prepare_ms'])} | ") if b else ""
        print(f"| {r['raster']} | {r['width']}x{r['height']} | {before}{f(r['prepare_ms'])} | "
              f"{f(r['thin_ms'])} | {f(r['skimage_ms'])} | {f(r['opencv_ms'])} | "
              f"{ratio(r['skimage_ms'], r['prepare_ms'])} | "
              f"{ratio(r['opencv_ms'], r['prepare_ms'])} | {met} |")
    if args.json:
        with open(args.json, "w") as out:
            json.dump(rows, out, indent=1)


if __name__ == "__main__":
    main()
