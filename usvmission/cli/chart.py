"""Command-line handlers for charts and grids: ``chart info``, ``grid``."""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path
from typing import Any

from usvmission.cli.common import (
    add_chart_options,
    add_vessel_args,
    bbox,
    chart_from_args,
    model_from_args,
    print_json,
)
from usvmission.cli.progress import big_output_warning, compile_notice
from usvmission.errors import UsvMissionError


def cmd_chart_info(args: argparse.Namespace) -> int:
    """``usvmission chart info PATH...``."""
    import shapely

    from usvmission.geo import geodesic_area_km2

    chart = chart_from_args(args, args.paths)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        coverage = chart.coverage()
    info: dict[str, Any] = {
        "sources": [c.path for c in chart.cells],
        "cells": [
            {"name": c.name, "band": c.band, "scale": c.scale, "edition": c.edition, "update": c.update,
             "issue_date": c.issue_date, "coverage_km2": c.coverage_km2, "source": c.path, "driver": c.driver,
             "producer": c.producer, "governs_km2": round(geodesic_area_km2(r), 3) if k < len(chart.regions) else None}
            for k, (c, r) in enumerate(zip(chart.cells, chart.regions or [None] * len(chart.cells)))
        ],
        "notes": list(chart.notes),
        "layers": chart.counts(),
        "bbox": [round(v, 7) for v in chart.bbox()],
        "coverage_bbox": [round(float(v), 7) for v in shapely.bounds(coverage)],
        "coverage_area_deg2": round(float(shapely.area(coverage)), 8),
    }
    if args.json:
        print_json(info)
        return 0
    for cell in info["cells"]:
        band = f"band {cell['band']}" if cell["band"] else "band ?"
        scale = f"1:{cell['scale']:,}" if cell["scale"] else "scale ?"
        print(f"{cell['name']}  {band}  {scale}  edition {cell['edition']}  update {cell['update'] or 0}  "
              f"issued {cell['issue_date'] or '?'}  coverage {cell['coverage_km2']:.1f} km2"
              + (f" (governs {cell['governs_km2']:.1f})" if cell["governs_km2"] is not None and len(info["cells"]) > 1 else "")
              + f"  producer {cell['producer'] or '?'}  {cell['source']}")
    print("bbox (W,S,E,N):", ", ".join(f"{v:.5f}" for v in info["bbox"]))
    print("coverage (W,S,E,N):", ", ".join(f"{v:.5f}" for v in info["coverage_bbox"]))
    for name, count in info["layers"].items():
        print(f"  {name:8s} {count:6d}")
    return 0


def cmd_grid(args: argparse.Namespace) -> int:
    """``usvmission grid CHART... --bbox W,S,E,N --hex-side S -o OUT``."""
    from usvmission.cli.progress import bar_callback
    from usvmission.output.grid_geojson import write_grid_geojson
    from usvmission.output.grid_gpkg import write_grid_gpkg
    from usvmission.output.plot import grid_picture

    for out in args.output or []:  # check every output name before writing any
        if Path(out).suffix.lower() not in (".png", ".geojson", ".json", ".gpkg"):
            raise UsvMissionError(f"output {out}: use a .png, .geojson or .gpkg file name")
    compile_notice()
    model, timings = model_from_args(args)
    t0 = time.perf_counter()
    for out in args.output or []:
        if Path(out).suffix.lower() == ".png":
            grid_picture(model, out)
        elif Path(out).suffix.lower() == ".gpkg":
            update, close = bar_callback()
            try:
                write_grid_gpkg(model, out, lambda k, n: update("cells", k, n))
            finally:
                close()
        else:
            from usvmission.output.grid_geojson import GEOJSON_BYTES_PER_CELL

            big_output_warning(out, model.grid.size * GEOJSON_BYTES_PER_CELL,
                               "write a .gpkg instead (written in chunks, indexed), or use --bbox or a larger --hex-side")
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
        "model_bytes_per_cell": round(model.env.model_bytes_per_cell, 2),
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
    info = chart.add_parser("info", help="the cells (band, scale, edition, update, coverage), layers and extent")
    info.add_argument("paths", nargs="+", metavar="CHART",
                      help="S-57 cells (.000), exchange sets (a folder with CATALOG.031), folders of cells, GeoPackage or GeoJSON")
    info.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    add_chart_options(info)
    info.set_defaults(handler=cmd_chart_info)

    grid = sub.add_parser("grid", help="build the hex environment model and write it as GeoJSON/PNG")
    grid.add_argument("charts", nargs="+", metavar="CHART", help="chart files or folders")
    grid.add_argument("--bbox", type=bbox, default=None, help="W,S,E,N in lon/lat (default: chart coverage)")
    add_vessel_args(grid)
    grid.add_argument("-o", "--output", action="append",
                      help="OUT.png (a picture), OUT.geojson or OUT.gpkg (every cell; GeoPackage for big grids); repeatable")
    grid.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    grid.set_defaults(handler=cmd_grid)
