#!/usr/bin/env python3
"""A tiny fleet manager on dpnav: register a map, plan for a few robots.

It registers a map file with a dpnav server, plans every robot's task in one
PlanPaths batch (as a fleet manager plans for many robots at once), then asks
ValidatePath whether each planned path is still free -- the check a fleet
manager makes before deciding to replan.

  PYTHONPATH=build/client/python/gen python3 client/python/fleet_manager.py \
      --target 127.0.0.1:50051 --map examples/maps/warehouse.json \
      --tasks examples/maps/warehouse.scen --robots 4

Tasks come from a scenario file in the MovingAI layout with world
coordinates (`bucket map width height sx sy gx gy optimal`), one robot per
line. Exit status: 0 when every robot got a valid path, 1 otherwise.

With --close X0,Y0,X1,Y1 (repeatable; needs the bearer token), it then does
what a fleet manager does when part of the floor closes: it watches the map
(WatchMap), blocks the boxes in one UpdateMap, waits for the new version's
event on the stream, validates every robot's path against that version and
replans the robots whose paths the change broke.
"""

import argparse
import json
import os
import sys

import grpc

from dpnav.v1 import dpnav_pb2
from dpnav.v1 import dpnav_pb2_grpc

# The same policy as the C++ client: round robin over the target's
# addresses, and UNAVAILABLE, a server's CANCELLED (calls caught by a
# server's shutdown) and RESOURCE_EXHAUSTED (a full queue; the server's
# pushback says when, and limits come with a pushback that forbids a retry)
# retried with backoff for idempotent calls.
SERVICE_CONFIG = json.dumps({
    "loadBalancingConfig": [{"round_robin": {}}],
    "methodConfig": [{
        "name": [{"service": "dpnav.v1.PathPlanner", "method": m}
                 for m in ("RegisterMap", "PlanPath", "PlanPaths",
                           "ValidatePath", "GetMap", "ListMaps")],
        "retryPolicy": {
            "maxAttempts": 5,
            "initialBackoff": "0.05s",
            "maxBackoff": "1s",
            "backoffMultiplier": 2,
            "retryableStatusCodes": ["UNAVAILABLE", "CANCELLED", "RESOURCE_EXHAUSTED"],
        },
    }],
})

FORMATS = {
    ".json": dpnav_pb2.EncodedMap.FORMAT_RECT_WORLD_JSON,
    ".map": dpnav_pb2.EncodedMap.FORMAT_MOVINGAI,
    ".yaml": dpnav_pb2.EncodedMap.FORMAT_ROS_YAML,
    ".yml": dpnav_pb2.EncodedMap.FORMAT_ROS_YAML,
}


def read_map(path):
    """The map file as a dpnav.v1.Map holding the file's bytes."""
    stem, ext = os.path.splitext(os.path.basename(path))
    if ext.lower() not in FORMATS:
        raise ValueError(f"{path}: expected .json, .map or .yaml")
    with open(path, "rb") as f:
        data = f.read()
    encoded = dpnav_pb2.EncodedMap(format=FORMATS[ext.lower()], data=data)
    if encoded.format == dpnav_pb2.EncodedMap.FORMAT_ROS_YAML:
        # The image the YAML names (a plain `image: file.pgm` line).
        image = None
        for line in data.decode("utf-8").splitlines():
            key, _, value = line.partition(":")
            if key.strip() == "image":
                image = value.split("#")[0].strip().strip("'\"")
        if not image:
            raise ValueError(f"{path}: no 'image' entry")
        with open(os.path.join(os.path.dirname(path), image), "rb") as f:
            encoded.image = f.read()
    return dpnav_pb2.Map(name=stem, encoded=encoded)


def read_tasks(path, robots):
    tasks = []
    with open(path) as f:
        for line in f:
            fields = line.split()
            if len(fields) != 9:
                continue
            sx, sy, gx, gy = (float(v) for v in fields[4:8])
            tasks.append(((sx, sy), (gx, gy)))
            if len(tasks) == robots:
                break
    return tasks


def parse_box(text):
    """X0,Y0,X1,Y1 as a dpnav.v1.Rectangle (corners in any order)."""
    try:
        x0, y0, x1, y1 = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected X0,Y0,X1,Y1, got {text!r}")
    return dpnav_pb2.Rectangle(min_x=min(x0, x1), min_y=min(y0, y1),
                               max_x=max(x0, x1), max_y=max(y0, y1))


def plan_all(stub, map_id, tasks, call):
    batch = dpnav_pb2.PlanPathsRequest(map_id=map_id)
    for (sx, sy), (gx, gy) in tasks:
        batch.queries.add(start=dpnav_pb2.Point(x=sx, y=sy),
                          goal=dpnav_pb2.Point(x=gx, y=gy))
    return stub.PlanPaths(batch, **call).results


def is_valid(stub, map_id, path, call):
    check = stub.ValidatePath(dpnav_pb2.ValidatePathRequest(map_id=map_id, path=path), **call)
    return check.valid, check.first_invalid_index


def close_and_replan(stub, map_id, boxes, tasks, paths, call):
    """Watch the map, block `boxes`, and replan the robots the new version breaks.

    Returns whether every robot has a valid path on the new version.
    """
    # The watch is in place once its first event (WATCHING) arrives, so an
    # update made after it cannot be missed.
    events = stub.WatchMap(dpnav_pb2.WatchMapRequest(map_id=map_id), **call)
    try:
        first = next(events)
        if first.kind != dpnav_pb2.WatchMapEvent.KIND_WATCHING:
            raise ValueError("WatchMap: the first event is not WATCHING")
        update = stub.UpdateMap(dpnav_pb2.UpdateMapRequest(map_id=map_id, block=boxes), **call)
        new_id = update.map_id
        print(f"update {new_id} (version {update.info.version} of {update.info.base_id}, "
              f"{len(boxes)} {'box' if len(boxes) == 1 else 'boxes'} blocked)")
        for event in events:
            if (event.kind == dpnav_pb2.WatchMapEvent.KIND_NEW_VERSION
                    and event.map_id == new_id):
                print(f"event NEW_VERSION {event.map_id} version {event.info.version}")
                break
    finally:
        events.cancel()

    broken = [robot for robot, path in enumerate(paths)
              if path is not None and not is_valid(stub, new_id, path, call)[0]]
    print("broken robots: " + (" ".join(str(r) for r in broken) if broken else "none"))
    if not broken:
        return all(path is not None for path in paths)
    replans = plan_all(stub, new_id, [tasks[r] for r in broken], call)
    all_ok = len(replans) == len(broken)
    for robot, result in zip(broken, replans):
        valid = (result.outcome == dpnav_pb2.OUTCOME_OK
                 and is_valid(stub, new_id, result.path, call)[0])
        all_ok = all_ok and valid
        outcome = dpnav_pb2.PlanOutcome.Name(result.outcome).removeprefix("OUTCOME_")
        print(f"robot {robot}: replanned on {new_id}: {outcome} length {result.length:.1f}, "
              f"{'valid' if valid else 'NOT valid'}")
    return all_ok


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--target", default="127.0.0.1:50051",
                        help="host:port, dns:///name:port or ipv4:a:p,b:q")
    parser.add_argument("--map", required=True, help=".json, .map or .yaml")
    parser.add_argument("--tasks", required=True, help="scenario file, one task per robot")
    parser.add_argument("--robots", type=int, default=4)
    parser.add_argument("--token", default=os.environ.get("DPNAV_TOKEN", ""),
                        help="bearer token (default: $DPNAV_TOKEN)")
    parser.add_argument("--deadline", type=float, default=30.0, help="seconds per call")
    parser.add_argument("--close", type=parse_box, action="append", default=[],
                        metavar="X0,Y0,X1,Y1",
                        help="after planning, block this box in an update and replan "
                             "the robots it breaks (repeatable)")
    args = parser.parse_args()

    metadata = [("authorization", f"Bearer {args.token}")] if args.token else []
    options = [("grpc.service_config", SERVICE_CONFIG), ("grpc.enable_retries", 1)]
    with grpc.insecure_channel(args.target, options=options) as channel:
        stub = dpnav_pb2_grpc.PathPlannerStub(channel)
        reg = stub.RegisterMap(dpnav_pb2.RegisterMapRequest(map=read_map(args.map)),
                               timeout=args.deadline, metadata=metadata)
        info = reg.info
        print(f"map {reg.map_id} ({info.name}, {info.kind}, "
              f"skeleton {info.skeleton_vertices} vertices)")

        tasks = read_tasks(args.tasks, args.robots)
        call = {"timeout": args.deadline, "metadata": metadata}
        plans = plan_all(stub, reg.map_id, tasks, call)

        all_ok = len(plans) == len(tasks) and len(tasks) > 0
        paths = []
        for robot, result in enumerate(plans):
            outcome = dpnav_pb2.PlanOutcome.Name(result.outcome).removeprefix("OUTCOME_")
            valid = (result.outcome == dpnav_pb2.OUTCOME_OK
                     and is_valid(stub, reg.map_id, result.path, call)[0])
            all_ok = all_ok and valid
            paths.append(result.path if valid else None)
            print(f"robot {robot}: {outcome} length {result.length:.1f} "
                  f"{len(result.path)} points, plan {result.plan_us} us, "
                  f"{'valid' if valid else 'NOT valid'}")
        if args.close:
            all_ok = close_and_replan(stub, reg.map_id, args.close, tasks, paths,
                                      call) and all_ok
    return 0 if all_ok else 1


if __name__ == "__main__":
    try:
        sys.exit(main())
    except grpc.RpcError as e:
        print(f"fleet_manager: error: {e.code().name}: {e.details()}", file=sys.stderr)
        sys.exit(1)
    except (OSError, ValueError) as e:
        print(f"fleet_manager: error: {e}", file=sys.stderr)
        sys.exit(1)
