#!/usr/bin/env python3
"""Compares `dpnav plan-tours` with dpnav-tour-oracle on tour files.

usage: tour_bench.py DPNAV ORACLE SAMPLES PLANNER MAP:TOURS ...
Prints one Markdown row per map: tours, OK, mean and max length / oracle,
median and p90 time per tour.
"""
import json
import statistics
import subprocess
import sys


def lines(cmd):
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return [json.loads(l) for l in out.splitlines() if l.strip()]


def main():
    dpnav, oracle, samples, planner = sys.argv[1:5]
    print("| map | planner | tours | OK | length / oracle mean | max | time per tour median | p90 |")
    print("|---|---|---|---|---|---|---|---|")
    for spec in sys.argv[5:]:
        m, tours = spec.split(":")
        got = lines([dpnav, "plan-tours", "--map", m, "--tours", tours, "--planner", planner])
        want = {o["id"]: o["length"] for o in lines([oracle, m, tours, samples])}
        ratios, times, ok = [], [], 0
        for g in got:
            times.append(g["time_us"])
            if g["status"] != "OK":
                continue
            ok += 1
            w = want.get(g["id"])
            if w:
                ratios.append(g["length"] / w)
        times.sort()
        name = m.rsplit("/", 1)[-1]
        print(f"| {name} | {planner} | {len(got)} | {ok} | {statistics.mean(ratios):.5f} | "
              f"{max(ratios):.5f} | {statistics.median(times) / 1000:.1f} ms | "
              f"{times[int(0.9 * (len(times) - 1))] / 1000:.1f} ms |")


if __name__ == "__main__":
    main()
