"""Command-line handlers for charts and grids: ``chart info``, ``grid``."""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path
from typing import Any

from usvmission.cli.common import add_vessel_args, bbox, model_from_args, print_json
from usvmission.cli.progress import big_output_warning, compile_notice
from usvmission.errors import UsvMissionError
from usvmission.output.grid_geojson import GEOJSON_BYTES_PER_CELL


def cmd_chart_info(args: argparse.Namespace) -> int:
    """``usvmission chart info PATH...``."""
    import shapely

    from usvmission.charts.reader import read_chart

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
        print_json(info)
        return 0
    for cell in info["cells"]:
        print(f"{cell['name']}  driver {cell['driver']}  producer {cell['producer']}  "
              f"edition {cell['edition']}  update {cell['update']}  issued {cell['issue_date']}")
    print("bbox (W,S,E,N):", ", ".join(f"{v:.5f}" for v in info["bbox"]))
    print("coverage (W,S,E,N):", ", ".join(f"{v:.5f}" for v in info["coverage_bbox"]))
    for name, count in info["layers"].items():
        print(f"  {name:8s} {count:6d}")
    return 0


def cmd_grid(args: argparse.Namespace) -> int:
    """``usvmission grid CHART... --bbox W,S,E,N --hex-side S -o OUT``."""
    from usvmission.output.grid_geojson import write_grid_geojson
    from usvmission.output.plot import grid_picture

    for out in args.output or []:  # check every output name before writing any
        if Path(out).suffix.lower() not in (".png", ".geojson", ".json"):
            raise UsvMissionError(f"output {out}: use a .geojson or .png file name")
    compile_notice()
    model, timings = model_from_args(args)
    t0 = time.perf_counter()
    for out in args.output or []:
        if Path(out).suffix.lower() == ".png":
            grid_picture(model, out)
        else:
            big_output_warning(out, model.grid.size * GEOJSON_BYTES_PER_CELL,
                               "use --bbox for a smaller area or a larger --hex-side")
            write_grid_geojson(model, out)
        if not args.json:
            print(f"wrote {out}")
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
        print_json(summary)
    else:
        print(f"{summary['cells']} cells ({summary['rows']} x {summary['cols']}), {summary['navigable']} navigable")
    return 0


def add_commands(sub: Any) -> None:
    """Register the chart and grid subcommands."""
    chart = sub.add_parser("chart", help="inspect charts").add_subparsers(dest="chart_command", required=True)
    info = chart.add_parser("info", help="layers, feature counts, bbox and edition of chart sources")
    info.add_argument("paths", nargs="+", metavar="CHART", help="S-57 cells (.000), folders of cells, GeoPackage or GeoJSON")
    info.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    info.set_defaults(handler=cmd_chart_info)

    grid = sub.add_parser("grid", help="build the hex environment model and write it as GeoJSON/PNG")
    grid.add_argument("charts", nargs="+", metavar="CHART", help="chart files or folders")
    grid.add_argument("--bbox", type=bbox, default=None, help="W,S,E,N in lon/lat (default: chart coverage)")
    add_vessel_args(grid)
    grid.add_argument("-o", "--output", action="append", help="OUT.geojson and/or OUT.png (repeatable)")
    grid.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    grid.set_defaults(handler=cmd_grid)
