#!/usr/bin/env python3
"""Plots bench/scaling_benchmark's JSON output (cost against map size).

    python3 bench/plot_scaling.py scaling.json bench/scaling.svg

Two log-log panels: preparation time (CPU-time median, ms) against raster
cells, and per-query time (median over the timed iterations, us) of dp_plus,
skeleton and visibility against raster cells, one line per series (paper world
at 4 resolutions, generated random grids, MovingAI maps). A dashed line of
slope 1 (time proportional to cells) is drawn for reference.

Needs matplotlib (Debian python3-matplotlib), a benchmark-only dependency.
`load_runs` is also used by bench/make_report.py and needs nothing but the
standard library.
"""

import json
import statistics
import sys


def load_runs(path):
    """{run_name: {field: value}} from a Google Benchmark JSON file.

    With repetitions, the 'median' aggregate of each run (times and counters);
    without, the mean over the run's iteration entries. Runs that were skipped
    with an error carry 'error_message'.
    """
    with open(path) as f:
        data = json.load(f)
    medians, iterations = {}, {}
    for b in data.get("benchmarks", []):
        # Drop the "/iterations:1/repeats:1"-style parts fixed settings add.
        name = "/".join(p for p in b.get("run_name", b["name"]).split("/") if ":" not in p)
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                medians[name] = b
        else:
            iterations.setdefault(name, []).append(b)
    runs = {}
    for name, entries in iterations.items():
        if name in medians:
            runs[name] = medians[name]
            continue
        merged = dict(entries[0])
        for key, value in entries[0].items():
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                merged[key] = statistics.mean(e.get(key, value) for e in entries)
        runs[name] = merged
    for name, b in medians.items():
        runs.setdefault(name, b)
    return runs, data.get("context", {})


def to_unit(value, unit, want):
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    return value * scale[unit] / scale[want]


def scaling_points(runs):
    """(prepare, query): prepare[series] = [(cells, ms, label)],
    query[(series, planner)] = [(cells, median_us, label)], sorted by cells."""
    prepare, query = {}, {}
    for name, b in runs.items():
        parts = name.split("/")
        if len(parts) < 4 or parts[0] != "Scale" or "error_message" in b:
            continue
        cells = b.get("cells", 0)
        if parts[1] == "Prepare":
            ms = to_unit(b["cpu_time"], b.get("time_unit", "ms"), "ms")
            prepare.setdefault(parts[2], []).append((cells, ms, parts[3]))
        elif parts[1] == "Query" and len(parts) >= 5:
            query.setdefault((parts[2], parts[4]), []).append(
                (cells, b.get("median_us", 0), parts[3]))
    for d in (prepare, query):
        for v in d.values():
            v.sort()
    return prepare, query


SERIES_STYLE = {"paper": ("o", "-"), "random": ("s", "--"), "movingai": ("^", ":")}
SERIES_LABEL = {
    "paper": "paper world rect-230 at 40/20/10/5 mm",
    "random": "random grids 64..1024 (20% blocked)",
    "movingai": "MovingAI maps 64..1024",
}
PLANNER_COLOR = {"dp_plus": "tab:red", "skeleton": "tab:green", "visibility": "tab:blue"}


def plot(runs, out_path, title_note=""):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    prepare, query = scaling_points(runs)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(12, 5))
    all_cells = [c for v in prepare.values() for c, _, _ in v]
    for series, pts in sorted(prepare.items()):
        marker, style = SERIES_STYLE.get(series, ("x", "-"))
        ax1.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, linestyle=style,
                 color="black", label=SERIES_LABEL.get(series, series))
        if series == "movingai":
            for cells, t, label in pts:
                ax1.annotate(label, (cells, t), textcoords="offset points", xytext=(4, -10),
                             fontsize=7, color="dimgrey")
    if all_cells:
        lo, hi = min(all_cells), max(all_cells)
        ref = [v for v in prepare.get("random", [])] or next(iter(prepare.values()))
        c0, t0 = ref[0][0], ref[0][1]
        ax1.plot([lo, hi], [t0 * lo / c0, t0 * hi / c0], color="grey", linestyle="-.",
                 linewidth=0.8, label="slope 1 (time ~ cells)")
    ax1.set_xscale("log")
    ax1.set_yscale("log")
    ax1.set_xlabel("raster cells")
    ax1.set_ylabel("preparation, CPU ms (median)")
    ax1.set_title("Preparation (rasterise, thin, skeleton graph)")
    ax1.grid(True, which="both", alpha=0.3)
    ax1.legend(fontsize=8)

    for (series, planner), pts in sorted(query.items()):
        marker, style = SERIES_STYLE.get(series, ("x", "-"))
        ax2.plot([p[0] for p in pts], [p[1] for p in pts], marker=marker, linestyle=style,
                 color=PLANNER_COLOR.get(planner, "black"), label=f"{planner}, {series}")
    ax2.set_xscale("log")
    ax2.set_yscale("log")
    ax2.set_xlabel("raster cells")
    ax2.set_ylabel("per query, us (median)")
    ax2.set_title("Per-query time")
    ax2.grid(True, which="both", alpha=0.3)
    ax2.legend(fontsize=7, ncol=1)
    if title_note:
        fig.suptitle(title_note, fontsize=9)
    fig.tight_layout()
    fig.savefig(out_path)


def main(argv):
    if len(argv) < 3:
        print(__doc__.strip().splitlines()[2].strip(), file=sys.stderr)
        return 2
    runs, context = load_runs(argv[1])
    note = "dpnav scaling_benchmark, %s, %s CPUs, load %s" % (
        context.get("date", "?"), context.get("num_cpus", "?"),
        ",".join("%.1f" % x for x in context.get("load_avg", [])) or "?")
    plot(runs, argv[2], note)
    print("wrote", argv[2])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
