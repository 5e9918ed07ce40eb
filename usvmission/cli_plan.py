"""Command-line handlers for planning: route, tour, plan, export."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from .errors import UsvMissionError


def _print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, default=str)
    sys.stdout.write("\n")


def cmd_route(args: argparse.Namespace) -> int:
    """``usvmission route CHART... --from LAT,LON --to LAT,LON``."""
    from .cli import _model_from_args
    from .plot import route_picture
    from .route import plan_route
    from .routejson import write_route_geojson

    square = {"square4": 4, "square8": 8}.get(args.method, 0)
    model, timings = _model_from_args(args, square=square)
    route = plan_route(model, args.from_, args.to, args.method, smooth=not args.no_smooth)
    timings.update(route.timings_s)
    if args.output:
        out = Path(args.output)
        stem = out.with_suffix("") if out.suffix.lower() in (".geojson", ".png", ".json") else out
        write_route_geojson(model, route, stem.with_suffix(".geojson"))
        m = route.metrics
        route_picture(
            model, stem.with_suffix(".png"), [route.xy], [route.raw_xy],
            [("start", *route.xy[0]), ("goal", *route.xy[-1])],
            f"{args.method} A*: {m.distance_nmi:.2f} nmi, {m.waypoint_count} waypoints, {m.turning_times} turns",
        )
    data = {
        **route.metrics.as_dict(),
        "cells": model.grid.size,
        "method": args.method,
        "waypoints": [[round(lat, 8), round(lon, 8)] for lat, lon in route.waypoints_latlon],
        "turns": [t.as_dict() for t in route.turns],
        "timings_s": timings,
    }
    if args.json:
        _print_json(data)
    else:
        print(f"{data['distance_nmi']:.3f} nmi, {data['waypoint_count']} waypoints, "
              f"{data['turning_times']} turns, {data['potential_hazards']} potential hazards")
        for lat, lon in route.waypoints_latlon:
            print(f"  {lat:.7f}, {lon:.7f}")
    return 0


def add_commands(sub: Any) -> None:
    """Register the planning subcommands."""
    from .cli import _add_vessel_args, _latlon

    route = sub.add_parser("route", help="plan a safe, smoothed path between two points")
    route.add_argument("charts", nargs="+")
    route.add_argument("--from", dest="from_", type=_latlon, required=True, metavar="LAT,LON")
    route.add_argument("--to", type=_latlon, required=True, metavar="LAT,LON")
    _add_vessel_args(route)
    route.add_argument("--method", choices=["improved", "hex", "square4", "square8", "dijkstra"], default="improved")
    route.add_argument("--no-smooth", action="store_true")
    route.add_argument("--json", action="store_true")
    route.add_argument("-o", "--output", help="OUT (writes OUT.geojson and OUT.png)")
    route.set_defaults(handler=cmd_route)
