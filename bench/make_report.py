#!/usr/bin/env python3
"""Writes bench/REPORT.md from the results directory bench/run_all.sh fills.

    python3 bench/make_report.py --results DIR --out bench/REPORT.md --mode quick

DIR holds the Google Benchmark JSON files (thinning.json, planner.json,
scaling.json, memory.json), the captured output of the other engineers'
scripts (*.out), machine.txt (written by run_all.sh) and commands.log (one
line per command: status, seconds, command). Missing parts are reported as
skipped with the reason recorded in DIR/skipped.txt. Standard library only.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_scaling import load_runs, scaling_points, to_unit  # noqa: E402


def fmt(x, digits=3):
    """A number with about `digits` significant digits, no exponent for usual sizes."""
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if x == 0:
        return "0"
    if math.isnan(x):
        return "nan"
    mag = math.floor(math.log10(abs(x)))
    decimals = max(0, digits - 1 - mag)
    return f"{x:,.{decimals}f}"


def kib(x):
    return "-" if x is None else f"{x / 1024:,.1f}"


def table(header, rows, text_cols=1):
    """A Markdown table: the first `text_cols` columns left-aligned, the rest right."""
    out = ["| " + " | ".join(header) + " |",
           "|" + "|".join("---" if i < text_cols else "---:" for i in range(len(header))) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def read(path):
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return None


def load(results, name):
    path = os.path.join(results, name)
    if not os.path.exists(path):
        return None
    try:
        runs, _ = load_runs(path)
        return runs
    except (ValueError, KeyError) as e:
        print(f"make_report: cannot read {path}: {e}", file=sys.stderr)
        return None


def ms(b):
    return to_unit(b["cpu_time"], b.get("time_unit", "ms"), "ms")


def us(b):
    return to_unit(b["cpu_time"], b.get("time_unit", "us"), "us")


def skipped_note(results, key):
    text = read(os.path.join(results, "skipped.txt")) or ""
    lines = [l.split(":", 1)[1].strip() for l in text.splitlines() if l.startswith(key + ":")]
    return ("Skipped: " + "; ".join(lines)) if lines else "Skipped: no results."


def section_preparation(results):
    runs = load(results, "thinning.json")
    out = ["## 1. Map preparation (bench/thinning_benchmark)", ""]
    out += reference_part(results)
    if runs is None:
        return out + [skipped_note(results, "thinning"), ""]
    out += ["All preparation benchmarks (bench/thinning_benchmark, separate run):", ""]
    rows = []
    for name, b in runs.items():
        if not name.startswith("Prepare/") or "error_message" in b:
            continue
        key = name[len("Prepare/"):]
        thin = runs.get("Thin/" + key)
        rows.append([key, f"{int(b.get('raster_w', 0))}x{int(b.get('raster_h', 0))}",
                     fmt(ms(b)), fmt(ms(thin)) if thin and "error_message" not in thin else "-",
                     fmt(b.get("thin_ms")), fmt(b.get("graph_ms")),
                     int(b.get("vertices", 0)), int(b.get("arcs", 0)),
                     int(b.get("zs_iters", 0))])
    out.append("CPU-time medians, ms. `prepare` = rasterise + thin + skeleton graph "
               "(SkeletonGraph::Build); `thin alone` = Zhang-Suen on the same raster; "
               "thin/graph = the build's own wall-clock split (last iteration; inflated by the "
               "machine's load).")
    out.append("")
    out.append(table(["raster", "cells", "prepare ms", "thin alone ms", "thin ms (wall)",
                      "graph ms (wall)", "vertices", "arcs", "ZS iters"], rows, 2))
    q = [(n, b) for n, b in runs.items() if n.startswith("SkeletonQuery/") and "error_message" not in b]
    if q:
        out += ["", table(["skeleton query", "CPU us / query", "length / optimum"],
                          [[n.split("/", 1)[1], fmt(us(b)), fmt(b.get("len_ratio"), 4)] for n, b in q])]
    return out + [""]


def reference_part(results):
    ref = read(os.path.join(results, "reference.out"))
    if ref is None:
        return [skipped_note(results, "reference"), ""]
    return (["dpnav against the skimage / OpenCV references on the same rasters, in one run "
             "(bench/prep_reference.py):", ""] + script_output(ref) + [""])


def section_queries(results):
    runs = load(results, "planner.json")
    out = ["## 2. Per-query time and path quality (bench/planner_benchmark)", ""]
    if runs is None:
        return out + [skipped_note(results, "planner"), ""]
    rows, by_map = [], {}
    for name, b in runs.items():
        parts = name.split("/")
        if len(parts) != 3 or "error_message" in b:
            continue
        _, m, planner = parts
        by_map.setdefault(m, {})[planner] = b
        rows.append([m, planner, fmt(us(b)), fmt(b.get("median_us")), fmt(b.get("p99_us")),
                     fmt(b.get("ratio_mean"), 5), fmt(b.get("ratio_max"), 5),
                     int(b.get("failed", 0))])
    out.append("`CPU us` = benchmark CPU time per query (cycling over the queries); median/p99 = "
               "the planner's own clock over one pass of the queries; length / optimum against "
               "the exact optimum.")
    out.append("")
    out.append(table(["map", "planner", "CPU us / query", "median us", "p99 us",
                      "length/opt mean", "length/opt max", "failed"], rows, 2))
    ratio_rows = []
    for m, d in by_map.items():
        if "dp_plus" in d and "visibility" in d and d["visibility"].get("median_us"):
            ratio_rows.append([m, fmt(d["dp_plus"].get("median_us", 0) / d["visibility"]["median_us"]),
                               fmt(us(d["dp_plus"]) / us(d["visibility"]))])
    if ratio_rows:
        out += ["", "Same-run ratios (target: dp_plus <= 1/5 of visibility = 0.2):", "",
                table(["map", "dp_plus / visibility (median)", "dp_plus / visibility (CPU)"],
                      ratio_rows)]
    return out + [""]


def loglog_slope(pts):
    xs = [math.log(p[0]) for p in pts if p[0] > 0 and p[1] > 0]
    ys = [math.log(p[1]) for p in pts if p[0] > 0 and p[1] > 0]
    if len(xs) < 2:
        return None
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    den = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / den if den else None


def section_scaling(results, plot_name):
    runs = load(results, "scaling.json")
    out = ["## 3. Scaling with map size (bench/scaling_benchmark)", ""]
    if runs is None:
        return out + [skipped_note(results, "scaling"), ""]
    prepare, query = scaling_points(runs)
    out.append(f"Plot: [{plot_name}]({plot_name}) (log-log). Preparation = "
               "PreparedMap::Create, CPU-time median; queries = median of the timed Plan() "
               "calls (steady clock). Series: `paper` = rect-230-s2026 at 40/20/10/5 mm; "
               "`random` = generated n x n grids, 20% blocked by random 6..16-cell squares "
               "(seed n), 20 random queries; `movingai` = room-64-64-8, maze-128-128-2, "
               "den520d, AR0011SR, TheFrozenSea, 50 queries spread evenly over each scenario file; length ratios of the random grids are to the visibility planner's exact length.")
    out.append("")
    rows = []
    for series in ("paper", "random", "movingai"):
        for cells, t, label in prepare.get(series, []):
            b = runs.get(f"Scale/Prepare/{series}/{label}", {})
            q, ratio = {}, {}
            failed = 0
            vis_nodes = 0
            for planner in ("dp_plus", "skeleton", "visibility"):
                qb = runs.get(f"Scale/Query/{series}/{label}/{planner}")
                if qb and "error_message" not in qb:
                    q[planner] = qb.get("median_us")
                    ratio[planner] = qb.get("ratio_mean")
                    failed += int(qb.get("failed", 0))
                    vis_nodes = max(vis_nodes, int(qb.get("vis_nodes", 0)))
            rows.append([series, label, f"{int(b.get('raster_w', 0))}x{int(b.get('raster_h', 0))}",
                         fmt(cells), fmt(t), fmt(q.get("dp_plus")), fmt(q.get("skeleton")),
                         fmt(q.get("visibility")), fmt(ratio.get("dp_plus"), 4),
                         fmt(ratio.get("skeleton"), 4), int(b.get("vertices", 0)), vis_nodes,
                         failed])
    out.append(table(["series", "map", "raster", "cells", "prepare ms", "dp_plus us",
                      "skeleton us", "visibility us", "dp_plus len/opt", "skeleton len/opt",
                      "S-graph vertices", "V-graph nodes", "failed queries"], rows, 3))
    slopes = []
    for series, pts in sorted(prepare.items()):
        s = loglog_slope(pts)
        slopes.append([series, "prepare", fmt(s, 2)])
    for (series, planner), pts in sorted(query.items()):
        slopes.append([series, planner, fmt(loglog_slope(pts), 2)])
    out += ["", "Least-squares log-log slopes (time ~ cells^k; 1 = linear in cells):", "",
            table(["series", "measure", "k"], slopes, 2)]
    return out + [""]


def section_memory(results):
    runs = load(results, "memory.json")
    out = ["## 5. Memory per prepared map (bench/memory_benchmark)", ""]
    if runs is None:
        return out + [skipped_note(results, "memory"), ""]
    out.append("`held` = PrepareStats::bytes_held (the project's accounting, what the server's "
               "map cache counts; without the lazy visibility graph); `heap` = glibc "
               "mallinfo2() in-use bytes after PreparedMap::Create minus before (input map "
               "already loaded); `RSS` = /proc/self/statm delta (pages, after malloc_trim). "
               "V-graph: VisibilityGraph::BytesHeld and the heap delta of its lazy build. KiB.")
    out.append("")
    rows = []
    tot_held = tot_heap = 0
    for name, b in runs.items():
        parts = name.split("/")
        if len(parts) != 3 or "error_message" in b:
            continue
        held, heap = b.get("bytes_held", 0), b.get("heap_delta", 0)
        tot_held += held
        tot_heap += heap
        rows.append([parts[1], parts[2], fmt(b.get("cells", 0)), kib(held), kib(heap),
                     fmt(heap / held if held else 0), kib(b.get("rss_delta")),
                     fmt(b.get("bytes_per_cell")), fmt(b.get("heap_per_cell")),
                     kib(b.get("vis_bytes")), kib(b.get("vis_heap_delta")),
                     int(b.get("vis_nodes", 0))])
    out.append(table(["kind", "map", "cells", "held KiB", "heap KiB", "heap / held", "RSS KiB",
                      "held B/cell", "heap B/cell", "V-graph held KiB", "V-graph heap KiB",
                      "V-graph nodes"], rows, 2))
    if tot_held:
        out += ["", f"All maps: heap / held = {tot_heap / tot_held:.3f}."]
    return out + [""]


def script_output(text, limit=8000):
    """Another script's stdout: as it is when it is Markdown (has a table), else fenced."""
    text = text.strip()
    if len(text) > limit:
        text = "...\n" + text[-limit:]
    if "|---" in text:
        return [text]
    return ["```", text, "```"]


def section_script(results, key, title, script):
    out = [f"## {title}", ""]
    text = read(os.path.join(results, key + ".out"))
    if text is None:
        return out + [skipped_note(results, key), ""]
    out += [f"Output of `{script}`:", ""] + script_output(text) + [""]
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--results", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--mode", default="full")
    ap.add_argument("--plot", default="scaling.svg")
    args = ap.parse_args()
    r = args.results
    machine = (read(os.path.join(r, "machine.txt")) or "").strip()
    load_end = "%.2f %.2f %.2f" % os.getloadavg()
    lines = ["# dpnav benchmark report", "",
             "Generated by `bench/run_all.sh" + (" --quick" if args.mode == "quick" else "") +
             "`; do not edit by hand. Commands and their sources: bench/README.md.", ""]
    if args.mode == "quick":
        lines += ["**Quick-mode figures** (few repetitions, short minimum times) **on a shared, "
                  "noisy 2-core machine**: indicative only; compare ratios within this run, "
                  "not absolute times across runs.", ""]
    lines += ["```", machine, f"load average at the end: {load_end}", "```", ""]
    lines += section_preparation(r)
    lines += section_queries(r)
    lines += section_scaling(r, args.plot)
    lines += section_script(r, "e2e", "4. End to end (bench/e2e_sweep.sh)", "bench/e2e_sweep.sh")
    lines += section_memory(r)
    lines += section_script(r, "overload", "Overload", "the overload script")
    log = read(os.path.join(r, "commands.log"))
    if log:
        root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
        log = log.replace(os.path.abspath(r), "$RESULTS").replace(
            os.path.relpath(os.path.abspath(r), root), "$RESULTS")
        lines += ["## Commands run", "", "exit status, seconds, command ($RESULTS = "
                  "<build-dir>/bench-results/<UTC time>):", "", "```", log.strip("\n"),
                  "```", ""]
    with open(args.out, "w") as f:
        f.write("\n".join(lines))
    print("wrote", args.out)


if __name__ == "__main__":
    main()
