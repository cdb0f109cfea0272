#!/usr/bin/env python3
"""Writes the seed corpora in corpus/<target>/ (small valid and invalid inputs).

Run from anywhere: python3 tests/fuzz/make_seeds.py. Seeds only grow the
corpora; crash reproducers are added by hand as corpus/<target>/crash-*.
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


# --- MovingAI .map -----------------------------------------------------------
with open(os.path.join(ROOT, "examples/maps/small.map"), "rb") as f:
    write("movingai", "small_map", f.read())
write("movingai", "tiny_ok", "type octile\nheight 2\nwidth 3\nmap\n.@G\nS.T\n")
write("movingai", "crlf_width_first", "type octile\r\nwidth 2\r\nheight 1\r\nmap\r\n..\r\n")
write("movingai", "short_row", "type octile\nheight 2\nwidth 3\nmap\n...\n..\n")
write("movingai", "extra_row", "type octile\nheight 1\nwidth 1\nmap\n.\n.\n")
write("movingai", "zero_height", "type octile\nheight 0\nwidth 3\nmap\n")
write("movingai", "huge_size", "type octile\nheight 1000000000\nwidth 1000000000\nmap\n.\n")
write("movingai", "negative", "type octile\nheight -1\nwidth 2\nmap\n..\n")
write("movingai", "no_map_line", "type octile\nheight 1\nwidth 1\n.\n")
write("movingai", "empty", "")

# --- ROS YAML + PGM (split at SEP) -------------------------------------------
SEP = "\n%%PGM%%\n"
YAML = "image: tiny.pgm\nresolution: 0.5\norigin: [1.0, -2.0, 0.0]\nnegate: 0\n"
P5 = b"P5\n# comment\n3 2\n255\n" + bytes([0, 255, 205, 255, 255, 0])
P2 = b"P2\n3 2\n255\n0 255 205\n255 255 0\n"
P16 = b"P5 2 1 65535\n" + struct.pack(">HH", 0, 65535)


def ros(name, yaml, pgm):
    write("ros_map", name, yaml.encode() + SEP.encode() + pgm)


ros("p5_trinary", YAML, P5)
ros("p2_thresholds", YAML + "occupied_thresh: 0.9\nfree_thresh: 0.1\n", P2)
ros("p16_negate", YAML.replace("negate: 0", "negate: 1"), P16)
ros("mode_scale", YAML + "mode: scale\n", P5)
ros("mode_raw", YAML + "mode: raw\n", b"P5 3 1 255\n" + bytes([0, 100, 255]))
ros("yaw_nonzero", YAML.replace("0.0]", "0.5]"), P5)
ros("no_image_key", "resolution: 0.5\norigin: [0, 0, 0]\n", P5)
ros("truncated_pgm", YAML, b"P5\n4 4\n255\n\x01\x02\x03")
ros("bad_resolution", YAML.replace("0.5", "-1"), P5)
ros("huge_pgm_header", YAML, b"P5\n1000000000 1000000000\n255\n\x00")
write("ros_map", "yaml_only", YAML)
write("ros_map", "not_yaml", "[: {\n" + SEP + "P5")

# --- Rect-world JSON ----------------------------------------------------------
write("rect_world_json", "one_box",
      '{"name": "w", "width": 10, "height": 5, "obstacles": '
      '[{"min_x": 1, "min_y": 1, "max_x": 2, "max_y": 4}]}')
write("rect_world_json", "no_obstacles", '{"width": 3.5, "height": 1e3}')
write("rect_world_json", "unknown_field", '{"width": 1, "height": 1, "colour": "red"}')
write("rect_world_json", "nan", '{"width": "NaN", "height": 1}')
write("rect_world_json", "inverted_box",
      '{"width": 4, "height": 4, "obstacles": [{"min_x": 3, "min_y": 0, "max_x": 1, "max_y": 2}]}')
write("rect_world_json", "zero_size", '{"width": 0, "height": 4}')
write("rect_world_json", "truncated", '{"width": 4, "height": 4, "obstacles": [{"min_x": ')
write("rect_world_json", "not_json", "width=4")
with open(os.path.join(ROOT, "examples/maps/warehouse.json"), "rb") as f:
    write("rect_world_json", "warehouse", f.read())

# --- Thinning rasters ---------------------------------------------------------
# Layout: w-1, h-1, flags, start i, start j, goal i, goal j, bits (see the
# target's comment).


def raster(name, rows, flags=0, start=(0, 0), goal=(0, 0)):
    h, w = len(rows), len(rows[0])
    bits = bytearray((w * h + 7) // 8)
    for j, row in enumerate(rows):
        for i, ch in enumerate(row):
            if ch == "#":
                k = j * w + i
                bits[k // 8] |= 1 << (k % 8)
    head = bytes([w - 1, h - 1, flags, start[0], start[1], goal[0], goal[1]])
    write("thinning", name, head + bytes(bits))


raster("block", ["######", "######", "######", "######"], 0, (0, 0), (5, 3))
raster("ring", ["#####", "#...#", "#...#", "#####"], 0, (0, 0), (4, 3))
raster("pinch", ["##..", "##..", "..##", "..##"], 1, (0, 0), (3, 3))
raster("pinch_no_rule", ["##..", "##..", "..##", "..##"], 0, (0, 0), (3, 3))
raster("corridor_spur", ["##########", "##########", "....##....", "....##...."], 4,
       (0, 0), (5, 3))
raster("no_cleanup", ["#######", "#######", "#######"], 2, (0, 0), (6, 2))
raster("checker", ["#.#.#.", ".#.#.#", "#.#.#.", ".#.#.#"], 1, (0, 0), (5, 3))
write("thinning", "all_ones_47x47", bytes([46, 46, 0, 0, 0, 46, 46]) + b"\xff" * 277)
write("thinning", "too_short", b"\x03\x03")

# --- PlanPathRequest (protobuf wire format, encoded by hand) ------------------


def varint(n):
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        if n:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def f_varint(field, n):
    return varint(field << 3) + varint(n)


def f_double(field, x):
    return varint(field << 3 | 1) + struct.pack("<d", x)


def f_bytes(field, b):
    if isinstance(b, str):
        b = b.encode()
    return varint(field << 3 | 2) + varint(len(b)) + b


def point(x, y):
    return f_double(1, x) + f_double(2, y)


ID_EVEN = "m_" + "0" * 32  # Last char '0': the grid map.
ID_ODD = "m_" + "0" * 31 + "1"  # Last char '1': the rectangle world.


def request(map_id, start, goal, planner=0, window=0, cell=0.0, iters=0, tol=0.0, radius=None):
    opts = b""
    if planner:
        opts += f_varint(1, planner)
    if window:
        opts += f_varint(2, window)
    if cell:
        opts += f_double(3, cell)
    if iters:
        opts += f_varint(4, iters)
    if tol:
        opts += f_double(5, tol)
    if radius is not None:
        opts += f_double(6, radius)
    return (f_bytes(1, map_id) + f_bytes(2, point(*start)) + f_bytes(3, point(*goal)) +
            f_bytes(4, opts))


T = "plan_path_request"
# Grid map: origin (-2, 1), 0.5 per cell, 8 x 8 world units.
write(T, "grid_dp_plus", request(ID_EVEN, (-1.5, 2.0), (5.5, 8.5), planner=1))
write(T, "grid_dp_w5", request(ID_EVEN, (-1.5, 2.0), (5.5, 8.5), planner=2, window=5))
write(T, "grid_skeleton", request(ID_EVEN, (-1.5, 8.0), (5.0, 1.5), planner=3))
write(T, "grid_visibility", request(ID_EVEN, (-1.5, 8.0), (5.0, 1.5), planner=4))
write(T, "grid_radius", request(ID_EVEN, (-1.5, 2.0), (5.5, 8.5), radius=0.6))
write(T, "grid_goal_blocked_tol", request(ID_EVEN, (-1.5, 2.0), (2.25, 3.0), tol=2.0))
write(T, "grid_outside", request(ID_EVEN, (-9.0, 2.0), (5.5, 8.5)))
# Rectangle world 10 x 10.
write(T, "rect_dp_plus", request(ID_ODD, (1.0, 1.0), (9.0, 9.0)))
write(T, "rect_dp_cell", request(ID_ODD, (1.0, 1.0), (9.0, 1.0), planner=2, cell=0.2, iters=50))
write(T, "rect_visibility", request(ID_ODD, (1.0, 9.0), (9.0, 1.0), planner=4))
write(T, "rect_huge_window", request(ID_ODD, (1.0, 1.0), (9.0, 9.0), planner=2, window=1000000))
write(T, "rect_same_point", request(ID_ODD, (1.0, 1.0), (1.0, 1.0)))
# Invalid: bad id, NaN, unknown planner, negative radius, garbage bytes.
write(T, "bad_id", request("m_xyz", (1.0, 1.0), (9.0, 9.0)))
write(T, "nan_start", request(ID_ODD, (float("nan"), 1.0), (9.0, 9.0)))
write(T, "inf_goal", request(ID_ODD, (1.0, 1.0), (float("inf"), 9.0)))
write(T, "unknown_planner", request(ID_ODD, (1.0, 1.0), (9.0, 9.0), planner=77))
write(T, "negative_radius", request(ID_ODD, (1.0, 1.0), (9.0, 9.0), radius=-1.0))
write(T, "not_proto", b"\xff\xff\xff\xff")
