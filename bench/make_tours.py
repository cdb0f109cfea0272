#!/usr/bin/env python3
"""Waypoint tours for the tour benchmark (bench/README.md, "Waypoint tours").

usage: make_tours.py MAP N_TOURS MIN_WAYPOINTS MAX_WAYPOINTS SEED > tours.jsonl

MAP is a rectangle-world .json (world units) or a MovingAI .map (cell
indices, as in .scen files). Every point is free; on MovingAI maps all the
points of a tour lie in the largest 4-connected free component. About a third
of the waypoints pass through the point exactly (r = 0), the rest allow a disc
of 0.5 to 3 % of the map's longer side; every fifth an ellipse [x, y, rx, ry].
"""
import json
import random
import sys
from collections import deque


def rect_world(path):
    w = json.load(open(path))
    boxes = [(o.get("min_x", 0), o.get("min_y", 0), o["max_x"], o["max_y"]) for o in w["obstacles"]]
    width, height = w["width"], w["height"]

    def free(x, y):
        return all(not (a < x < c and b < y < d) for a, b, c, d in boxes)

    def sample(rng):
        while True:
            x, y = rng.uniform(0, width), rng.uniform(0, height)
            if free(x, y):
                return [round(x, 1), round(y, 1)]

    return max(width, height), sample


def movingai(path):
    lines = open(path).read().split("\n")
    h = int(lines[1].split()[1])
    w = int(lines[2].split()[1])
    rows = lines[4:4 + h]
    free = [[rows[y][x] in ".GS" for x in range(w)] for y in range(h)]
    comp = [[-1] * w for _ in range(h)]
    best, best_cells = -1, []
    for y0 in range(h):
        for x0 in range(w):
            if not free[y0][x0] or comp[y0][x0] >= 0:
                continue
            cells, q = [], deque([(x0, y0)])
            comp[y0][x0] = len(cells)
            while q:
                x, y = q.popleft()
                cells.append((x, y))
                for nx, ny in ((x + 1, y), (x - 1, y), (x, y + 1), (x, y - 1)):
                    if 0 <= nx < w and 0 <= ny < h and free[ny][nx] and comp[ny][nx] < 0:
                        comp[ny][nx] = 0
                        q.append((nx, ny))
            if len(cells) > len(best_cells):
                best_cells = cells

    def sample(rng):
        x, y = rng.choice(best_cells)
        return [x, y]

    return max(w, h), sample


def main():
    path, n, lo, hi, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4]), int(sys.argv[5])
    scale, sample = movingai(path) if path.endswith(".map") else rect_world(path)
    rng = random.Random(seed)
    for k in range(n):
        via = []
        for i in range(rng.randint(lo, hi)):
            x, y = sample(rng)
            kind = rng.random()
            if i % 5 == 4:
                via.append([x, y, round(scale * rng.uniform(0.005, 0.03), 2),
                            round(scale * rng.uniform(0.005, 0.03), 2)])
            elif kind < 0.33:
                via.append([x, y, 0])
            else:
                via.append([x, y, round(scale * rng.uniform(0.005, 0.03), 2)])
        print(json.dumps({"id": k, "start": sample(rng), "goal": sample(rng), "via": via}))


if __name__ == "__main__":
    main()
