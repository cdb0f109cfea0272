#!/usr/bin/env python3
"""Writes docs/figures/README.md from the JSON lines of `dpnav render`.

Usage: figures_index.py INDEX.jsonl OUT.md [--max-bytes N]

Each input line is what `dpnav render` printed, plus "name" and "caption"
(added by scripts/make-figures.sh). Fails when a picture is over --max-bytes,
so nothing too big for the repository gets checked in.
"""
import argparse
import json
import os
import sys


def length_text(value, units):
    return f"{value:.2f} {units}".strip()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("index")
    ap.add_argument("out")
    ap.add_argument("--max-bytes", type=int, default=2 * 1024 * 1024)
    args = ap.parse_args()

    out_dir = os.path.dirname(os.path.abspath(args.out))
    figures = []
    with open(args.index, encoding="utf-8") as f:
        for line in f:
            if line.strip():
                figures.append(json.loads(line))

    too_big = []
    lines = [
        "# Figures",
        "",
        "Made by `scripts/make-figures.sh` with `dpnav render` (do not edit by hand;",
        "rerun the script). The maps come from `../shared`: the paper world",
        "`rect-020-s2026` (13 x 10 m, 20 rectangles, millimetres) and the ROS",
        "`warehouse` map from nav2_bringup (1006 x 1674 cells of 3 cm, metres).",
        "Dark: obstacles; light blue: the thinning image; green: the skeleton graph;",
        "dashed orange: the initial (skeleton) path; purple, fading: the paper's DP",
        "iterations; blue: `dp`; red: `dp_plus`; green: the exact shortest path",
        "(`visibility`).",
        "",
    ]
    for fig in figures:
        name = fig["name"]
        svg = f"{name}.svg"
        png = f"{name}.png"
        sizes = {}
        for fn in (svg, png):
            path = os.path.join(out_dir, fn)
            if os.path.exists(path):
                sizes[fn] = os.path.getsize(path)
                if sizes[fn] > args.max_bytes:
                    too_big.append(f"{fn}: {sizes[fn]} bytes")
        image = png if png in sizes else svg
        lines += [f"## {name}", "", fig["caption"] + ".", "", f"![{name}]({image})", ""]
        facts = [f"skeleton graph: {fig['skeleton_vertices']} vertices, "
                 f"{fig['skeleton_arcs']} arcs"]
        if "thinning_iterations" in fig:
            facts.append(f"thinning iterations drawn: {fig['thinning_iterations']}")
        lines += ["- " + f for f in facts]
        units = fig.get("units", "")
        for p in fig.get("paths", []):
            lines.append(f"- {p['label']}: {length_text(p['length'], units)} "
                         f"({p['points']} points)")
        if fig.get("iteration_lengths"):
            its = fig["iteration_lengths"]
            lines.append(f"- DP iterations drawn: {len(its)}, length "
                         f"{length_text(its[0], units)} after the first, "
                         f"{length_text(its[-1], units)} after the last")
        for note in fig.get("notes", []):
            lines.append(f"- {note}")
        lines.append("- files: " + ", ".join(
            f"[{fn}]({fn}) ({sizes[fn] // 1024} KiB)" for fn in sizes))
        lines.append("")

    with open(args.out, "w", encoding="utf-8") as f:
        f.write("\n".join(lines))
    if too_big:
        print("figures_index: over the size limit: " + "; ".join(too_big), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
