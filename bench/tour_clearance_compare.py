#!/usr/bin/env python3
"""Tours with --min-clearance: two dpnav builds on the same tours (bench/README.md,
"Tours with min_clearance: per-passage fallback").

usage: tour_clearance_compare.py OLD_DPNAV NEW_DPNAV MAP TOURS C

Runs `dpnav plan-tours --min-clearance C` of both binaries (OLD: the whole-tour
fallback, which prints only "clearance_fallback"; NEW: per passage, with
"fallbacks") and prints, over the tours OLD fell back on and both planned: the
median share of the path's length inside fallback passages (OLD: the whole
path), passages per tour, the length ratio NEW / OLD and the time_us medians
and their ratio (measured in the same run), and whether `reached` agrees.
"""
import json
import math
import statistics
import subprocess
import sys


def run(binary, map_path, tours, c):
    out = subprocess.run([binary, "plan-tours", "--map", map_path, "--tours", tours,
                          "--min-clearance", str(c)], capture_output=True, text=True,
                         check=True).stdout
    return [json.loads(line) for line in out.splitlines() if line.strip()]


def length(path, i, j):
    return sum(math.dist(path[k], path[k + 1]) for k in range(i, j))


def fallback_share(line):
    path = line.get("path", [])
    total = length(path, 0, len(path) - 1)
    if "fallbacks" not in line:
        return 1.0 if line.get("clearance_fallback") else 0.0
    inside = 0.0
    for f in line["fallbacks"]:
        i = path.index(f["from"])
        inside += length(path, i, path.index(f["to"], i))
    return inside / total if total > 0 else 0.0


def main():
    if len(sys.argv) != 6:
        sys.exit(__doc__)
    old_bin, new_bin, map_path, tours, c = sys.argv[1:6]
    old = run(old_bin, map_path, tours, float(c))
    new = run(new_bin, map_path, tours, float(c))
    both = [(o, n) for o, n in zip(old, new)
            if o.get("clearance_fallback") and o["status"] == "OK" and n["status"] == "OK"]
    print(f"{map_path.split('/')[-1]} C={c}: {len(old)} tours, {len(both)} fell back")
    if not both:
        return
    med = statistics.median
    print("  share of length in fallbacks: old %.3f new %.3f" %
          (med(fallback_share(o) for o, _ in both), med(fallback_share(n) for _, n in both)))
    print("  passages per tour (new): %.1f" % med(len(n["fallbacks"]) for _, n in both))
    print("  length new/old: %.3f" % med(n["length"] / o["length"] for o, n in both))
    print("  time_us old %.0f new %.0f, new/old %.2f" %
          (med(o["time_us"] for o, _ in both), med(n["time_us"] for _, n in both),
           med(n["time_us"] / o["time_us"] for o, n in both)))
    print("  reached equal:", all(o["reached"] == n["reached"] for o, n in both))


if __name__ == "__main__":
    main()
