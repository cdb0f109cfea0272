#!/usr/bin/env python3
"""One fleet order on dpnav: waypoints with allowed deviations, headings, arcs.

It registers a map file with a dpnav server, sends one PlanPath order (a tour
through waypoints, each passed within a disc or an axis-aligned ellipse, with
start and goal headings, a turning radius, a minimum clearance and a speed),
asks ValidatePath whether the answer is free, and prints one JSON object: the
outcome, the length, how many waypoints were reached, the least clearance and
where, the ETA, the arcs of the driven curve and the path. With --render it
also asks RenderPath for the order's picture (waypoints, deviation shapes,
arcs, least-clearance point) and writes it. RenderPath plans its dp_plus path
with the same --min-clearance or --clearance-weight (its narrower passages
drawn as a band) but the tour through the waypoints it draws plainly, so with
--via and a clearance the drawn tour can differ from the printed path.

  PYTHONPATH=build/client/python/gen python3 client/python/order_client.py \\
      --target 127.0.0.1:50051 --map examples/maps/warehouse.json \\
      --from 500,500 --to 19500,11500 --via 7000,6000,600 --via 16000,3000,800,400 \\
      --start-heading 90 --goal-heading 0 --turning-radius 300 --min-clearance 200 \\
      --speed 1000 --render order.svg

--clearance-weight W (in [0, 1], not with --min-clearance) is the
clearance/length dial: keep W times the skeleton route's greatest clearance
where it fits. --via takes X,Y (through the point), X,Y,R (a disc) or
X,Y,RX,RY (an ellipse); headings are degrees (0 = +x, counter-clockwise).
Exit status: 0 when the order was planned, reached every waypoint and the
path is valid; 1 otherwise (a server error is one line on stderr); 2 for bad
arguments.
"""

import argparse
import json
import math
import os
import sys

import grpc

from dpnav.v1 import dpnav_pb2
from dpnav.v1 import dpnav_pb2_grpc
from fleet_manager import SERVICE_CONFIG, read_map


def parse_numbers(text, counts, what):
    try:
        values = [float(v) for v in text.split(",")]
    except ValueError:
        values = []
    if len(values) not in counts or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return values


def parse_point(text):
    x, y = parse_numbers(text, (2,), "X,Y")
    return dpnav_pb2.Point(x=x, y=y)


def parse_waypoint(text):
    """X,Y | X,Y,R | X,Y,RX,RY as a dpnav.v1.Waypoint (deviations >= 0)."""
    v = parse_numbers(text, (2, 3, 4), "X,Y, X,Y,R or X,Y,RX,RY")
    if any(d < 0 for d in v[2:]):
        raise argparse.ArgumentTypeError(f"deviations must be >= 0, got {text!r}")
    w = dpnav_pb2.Waypoint(position=dpnav_pb2.Point(x=v[0], y=v[1]))
    if len(v) == 3:
        w.allowed_deviation = v[2]
    elif len(v) == 4:
        if (v[2] > 0) != (v[3] > 0):
            raise argparse.ArgumentTypeError(f"give both semi-axes or neither, got {text!r}")
        w.deviation_x, w.deviation_y = v[2], v[3]
    return w


def non_negative(text):
    try:
        v = float(text)
    except ValueError:
        v = -1
    if not math.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError(f"expected a number >= 0, got {text!r}")
    return v


def fraction(text):
    v = non_negative(text)
    if v > 1:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {text!r}")
    return v


def heading(text):
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected degrees, got {text!r}")
    return math.radians(v)


def order_request(args, map_id):
    request = dpnav_pb2.PlanPathRequest(
        map_id=map_id, start=args.start, goal=args.goal, waypoints=args.via,
        turning_radius=args.turning_radius, min_clearance=args.min_clearance,
        clearance_weight=args.clearance_weight, speed=args.speed, acceleration=args.acceleration)
    if args.start_heading is not None:
        request.start_heading = args.start_heading
    if args.goal_heading is not None:
        request.goal_heading = args.goal_heading
    return request


def render_request(args, map_id):
    """The order's picture: the same waypoints, radius, headings and clearance."""
    request = dpnav_pb2.RenderPathRequest(
        map_id=map_id, start=args.start, goal=args.goal, planners=[dpnav_pb2.PLANNER_DP_PLUS],
        waypoints=args.via, turning_radius=args.turning_radius, show_clearance=True,
        min_clearance=args.min_clearance, clearance_weight=args.clearance_weight,
        format=(dpnav_pb2.IMAGE_FORMAT_PNG if args.render.lower().endswith(".png")
                else dpnav_pb2.IMAGE_FORMAT_SVG))
    if args.start_heading is not None:
        request.start_heading = args.start_heading
    if args.goal_heading is not None:
        request.goal_heading = args.goal_heading
    return request


def summary(map_id, plan, valid):
    out = {
        "map_id": map_id,
        "status": dpnav_pb2.PlanOutcome.Name(plan.outcome).removeprefix("OUTCOME_"),
    }
    if plan.message:
        out["message"] = plan.message
    out.update({
        "length": plan.length,
        "reached": plan.waypoints_reached,
        "min_clearance": plan.min_clearance,
        "min_clearance_at": [plan.min_clearance_at.x, plan.min_clearance_at.y],
    })
    if plan.arrival_s:
        out["eta_s"] = plan.eta_s
    out["arcs"] = sum(1 for a in plan.arcs if a.radius > 0)
    if plan.arcs:
        out["driven_length"] = plan.driven_length
        out["kept_corners"] = list(plan.kept_corners)
        out["start_heading_honoured"] = plan.start_heading_honoured
        out["goal_heading_honoured"] = plan.goal_heading_honoured
    if plan.clearance_fallbacks:
        out["clearance_fallbacks"] = [[f.first_vertex, f.last_vertex, f.clearance]
                                      for f in plan.clearance_fallbacks]
    out["valid"] = valid
    out["path"] = [[p.x, p.y] for p in plan.path]
    return out


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", default="127.0.0.1:50051",
                        help="host:port, dns:///name:port or ipv4:a:p,b:q")
    parser.add_argument("--map", required=True, help=".json, .map or .yaml")
    parser.add_argument("--from", dest="start", type=parse_point, required=True, metavar="X,Y")
    parser.add_argument("--to", dest="goal", type=parse_point, required=True, metavar="X,Y")
    parser.add_argument("--via", type=parse_waypoint, action="append", default=[],
                        metavar="X,Y[,R]", help="a waypoint, in order (repeatable)")
    parser.add_argument("--start-heading", type=heading, metavar="DEG")
    parser.add_argument("--goal-heading", type=heading, metavar="DEG")
    parser.add_argument("--turning-radius", type=non_negative, default=0.0, metavar="R")
    parser.add_argument("--min-clearance", type=non_negative, default=0.0, metavar="C")
    parser.add_argument("--clearance-weight", type=fraction, default=0.0, metavar="W",
                        help="the clearance/length dial in [0, 1]")
    parser.add_argument("--speed", type=non_negative, default=0.0, metavar="V")
    parser.add_argument("--acceleration", type=non_negative, default=0.0, metavar="A")
    parser.add_argument("--render", metavar="FILE", help="also write the picture (.svg or .png)")
    parser.add_argument("--token", default=os.environ.get("DPNAV_TOKEN", ""),
                        help="bearer token (default: $DPNAV_TOKEN)")
    parser.add_argument("--deadline", type=float, default=30.0, help="seconds per call")
    args = parser.parse_args()
    if args.min_clearance > 0 and args.clearance_weight > 0:
        parser.error("give --min-clearance or --clearance-weight, not both")
    if args.render and not args.render.lower().endswith((".svg", ".png")):
        parser.error("--render: the file must end in .svg or .png")
    return args


def main():
    args = parse_args()
    metadata = [("authorization", f"Bearer {args.token}")] if args.token else []
    call = {"timeout": args.deadline, "metadata": metadata}
    options = [("grpc.service_config", SERVICE_CONFIG), ("grpc.enable_retries", 1)]
    with grpc.insecure_channel(args.target, options=options) as channel:
        stub = dpnav_pb2_grpc.PathPlannerStub(channel)
        map_id = stub.RegisterMap(dpnav_pb2.RegisterMapRequest(map=read_map(args.map)),
                                  **call).map_id
        plan = stub.PlanPath(order_request(args, map_id), **call)
        ok = plan.outcome == dpnav_pb2.OUTCOME_OK and plan.waypoints_reached == len(args.via)
        valid = False
        if plan.path:
            valid = stub.ValidatePath(
                dpnav_pb2.ValidatePathRequest(map_id=map_id, path=plan.path), **call).valid
        out = summary(map_id, plan, valid)
        if args.render:
            picture = stub.RenderPath(render_request(args, map_id), **call)
            with open(args.render, "wb") as f:
                f.write(picture.image)
            out["picture"] = {"out": args.render, "content_type": picture.content_type,
                              "bytes": len(picture.image)}
    print(json.dumps(out))
    return 0 if ok and valid else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except grpc.RpcError as e:
        print(f"order_client: error: {e.code().name}: {e.details()}", file=sys.stderr)
        sys.exit(1)
    except (OSError, ValueError) as e:
        print(f"order_client: error: {e}", file=sys.stderr)
        sys.exit(1)
