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
        batch = dpnav_pb2.PlanPathsRequest(map_id=reg.map_id)
        for (sx, sy), (gx, gy) in tasks:
            batch.queries.add(start=dpnav_pb2.Point(x=sx, y=sy),
                              goal=dpnav_pb2.Point(x=gx, y=gy))
        plans = stub.PlanPaths(batch, timeout=args.deadline, metadata=metadata)

        all_ok = len(plans.results) == len(tasks) and len(tasks) > 0
        for robot, result in enumerate(plans.results):
            outcome = dpnav_pb2.PlanOutcome.Name(result.outcome).removeprefix("OUTCOME_")
            valid = False
            if result.outcome == dpnav_pb2.OUTCOME_OK:
                check = stub.ValidatePath(
                    dpnav_pb2.ValidatePathRequest(map_id=reg.map_id, path=result.path),
                    timeout=args.deadline, metadata=metadata)
                valid = check.valid
            all_ok = all_ok and valid
            print(f"robot {robot}: {outcome} length {result.length:.1f} "
                  f"{len(result.path)} points, plan {result.plan_us} us, "
                  f"{'valid' if valid else 'NOT valid'}")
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
