"""
The ``usvmission`` command line: thin handlers over the library.

Every handler parses its arguments, calls the library and writes its outputs.
A :class:`~usvmission.errors.UsvMissionError` becomes one line on stderr and
exit status 1; usage errors exit with 2 (argparse).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .errors import UsvMissionError

Handler = Callable[[argparse.Namespace], int]


def _latlon(text: str) -> tuple[float, float]:
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not LAT,LON") from None
    if not (math.isfinite(lat) and math.isfinite(lon)) or abs(lat) > 90 or abs(lon) > 180:
        raise argparse.ArgumentTypeError(f"{text!r} is not a valid LAT,LON")
    return lat, lon


def _bbox(text: str) -> tuple[float, float, float, float]:
    try:
        w, s, e, n = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not W,S,E,N") from None
    return w, s, e, n


def _add_vessel_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--hex-side", default="50 m", help='hex side, "50 m" or "0.002 deg" (default 50 m)')
    p.add_argument("--draft-m", type=float, default=None)
    p.add_argument("--under-keel-m", type=float, default=None)
    p.add_argument("--hazard-clearance-m", type=float, default=None)


def _vessel(args: argparse.Namespace) -> Any:
    from .vessel import VesselProfile

    base = VesselProfile()
    try:
        return VesselProfile(
            draft_m=base.draft_m if args.draft_m is None else args.draft_m,
            under_keel_m=base.under_keel_m if args.under_keel_m is None else args.under_keel_m,
            hazard_clearance_m=base.hazard_clearance_m if args.hazard_clearance_m is None else args.hazard_clearance_m,
        )
    except ValueError as exc:
        raise UsvMissionError(str(exc)) from None


def _print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, default=str)
    sys.stdout.write("\n")


def cmd_chart_info(args: argparse.Namespace) -> int:
    """``usvmission chart info PATH...``."""
    import shapely

    from .chart import read_chart

    chart = read_chart(args.paths)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        coverage = chart.coverage()
    info: dict[str, Any] = {
        "sources": [c.path for c in chart.cells],
        "cells": [
            {"name": c.name, "driver": c.driver, "producer": c.producer, "edition": c.edition,
             "update": c.update, "issue_date": c.issue_date}
            for c in chart.cells
        ],
        "layers": chart.counts(),
        "bbox": [round(v, 7) for v in chart.bbox()],
        "coverage_bbox": [round(float(v), 7) for v in shapely.bounds(coverage)],
        "coverage_area_deg2": round(float(shapely.area(coverage)), 8),
    }
    if args.json:
        _print_json(info)
        return 0
    for cell in info["cells"]:
        print(f"{cell['name']}  driver {cell['driver']}  producer {cell['producer']}  "
              f"edition {cell['edition']}  update {cell['update']}  issued {cell['issue_date']}")
    print("bbox (W,S,E,N):", ", ".join(f"{v:.5f}" for v in info["bbox"]))
    print("coverage (W,S,E,N):", ", ".join(f"{v:.5f}" for v in info["coverage_bbox"]))
    for name, count in info["layers"].items():
        print(f"  {name:8s} {count:6d}")
    return 0


def _model_from_args(args: argparse.Namespace, square: int = 0) -> tuple[Any, dict[str, float]]:
    from .chart import read_chart
    from .model import build_model
    from .units import parse_hex_side

    side = parse_hex_side(args.hex_side)
    t0 = time.perf_counter()
    chart = read_chart(args.charts)
    t1 = time.perf_counter()
    model = build_model(chart, _vessel(args), side, getattr(args, "bbox", None), square=square)
    t2 = time.perf_counter()
    return model, {"chart": t1 - t0, "grid": t2 - t1}


def cmd_grid(args: argparse.Namespace) -> int:
    """``usvmission grid CHART... --bbox W,S,E,N --hex-side S -o OUT``."""
    from .gridjson import write_grid_geojson
    from .plot import grid_picture

    for out in args.output or []:  # check every output name before writing any
        if Path(out).suffix.lower() not in (".png", ".geojson", ".json"):
            raise UsvMissionError(f"output {out}: use a .geojson or .png file name")
    model, timings = _model_from_args(args)
    t0 = time.perf_counter()
    for out in args.output or []:
        if Path(out).suffix.lower() == ".png":
            grid_picture(model, out)
        else:
            write_grid_geojson(model, out)
    timings["write"] = time.perf_counter() - t0
    summary = {
        "cells": model.grid.size,
        "rows": model.grid.nrows,
        "cols": model.grid.ncols,
        "navigable": int(model.env.navigable.sum()),
        "hex_side": args.hex_side,
        "timings_s": {**timings, **{f"grid.{k}": v for k, v in model.timings_s.items()}},
    }
    if args.json:
        _print_json(summary)
    else:
        print(f"{summary['cells']} cells ({summary['rows']} x {summary['cols']}), {summary['navigable']} navigable")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = argparse.ArgumentParser(prog="usvmission", description=__doc__.splitlines()[1])
    sub = parser.add_subparsers(dest="command", required=True)

    chart = sub.add_parser("chart", help="inspect charts").add_subparsers(dest="chart_command", required=True)
    info = chart.add_parser("info", help="layers, feature counts, bbox and edition of chart sources")
    info.add_argument("paths", nargs="+")
    info.add_argument("--json", action="store_true")
    info.set_defaults(handler=cmd_chart_info)

    grid = sub.add_parser("grid", help="build the hex environment model and write it as GeoJSON/PNG")
    grid.add_argument("charts", nargs="+")
    grid.add_argument("--bbox", type=_bbox, default=None, help="W,S,E,N in lon/lat (default: chart coverage)")
    _add_vessel_args(grid)
    grid.add_argument("-o", "--output", action="append", help="OUT.geojson and/or OUT.png (repeatable)")
    grid.add_argument("--json", action="store_true")
    grid.set_defaults(handler=cmd_grid)

    from . import cli_plan, cli_vehicle

    cli_plan.add_commands(sub)
    cli_vehicle.add_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``usvmission`` script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Handler = args.handler
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return handler(args)
    except UsvMissionError as exc:
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 1


if __name__ == "__main__":
    sys.exit(main())
