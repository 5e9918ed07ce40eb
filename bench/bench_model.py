"""
Model building with the chart-safety rules (issue 11) and with quilting (issue 12).

Each build runs in a fresh process, as a user meets it (read the cells, build the navigable area, label the grid),
and reports its wall time and peak RSS. Baselines run in the same benchmark, alternating with the new build:

1. ``rules``: US4MD81M and US5WA22M, all the new classes (structures, soundings, overhead, areas, lanes, zones;
   clearance from every boundary) against the previous build (depth areas, land, rocks/wrecks/obstructions only,
   reproduced here from the old code). Budget: at most 2x the old build time.
2. ``quilt``: the whole S-64 exchange set plus US4MD81M + US5MD1MC: catalogue + quilting + model, against reading
   the same cells merged without quilting.

Usage: ``python bench/bench_model.py [rules] [quilt] [--repeat N]``.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

import numpy as np
from common import ROOT, SHARED, cell, cpu_note

OLD_CLASSES = {
    "LNDARE": (), "COALNE": (), "DEPARE": ("DRVAL1", "DRVAL2"), "DRGARE": ("DRVAL1", "DRVAL2"),
    "UWTROC": ("VALSOU",), "WRECKS": ("VALSOU",), "OBSTRN": ("VALSOU",), "M_COVR": ("CATCOV",),
}


#: The S-64 exchange set's area and Annapolis (US4MD81M over US5MD1MC), W, S, E, N.
QUILT_BOXES = ((60.76, -32.64, 61.34, -32.31), (-76.58, 38.85, -76.35, 39.03))


def old_area(chart, vessel, frame):  # type: ignore[no-untyped-def]
    """The navigable area as the previous release built it: depth, land, buffered dangers."""
    import shapely

    from usvmission.charts.navigable import NavigableArea

    coverage_ll = chart.coverage()
    to_m = frame.geometry_to_xy
    clip = shapely.buffer(to_m(coverage_ll), 2 * vessel.hazard_clearance_m + 10.0)
    coverage = to_m(coverage_ll)
    deep = []
    for name in ("DEPARE", "DRGARE"):
        layer = chart.layer(name).of_dimension(2)
        drval1 = np.nan_to_num(layer.attribute("DRVAL1"), nan=-np.inf)
        deep.append(layer.geometries[drval1 >= vessel.required_depth_m])
    water = shapely.intersection(shapely.union_all(shapely.make_valid(to_m(np.concatenate(deep)))), coverage)
    land = shapely.intersection(shapely.union_all(shapely.make_valid(to_m(chart.layer("LNDARE").of_dimension(2).geometries))), clip)
    found = []
    for name in ("UWTROC", "WRECKS", "OBSTRN"):
        layer = chart.layer(name)
        valsou = layer.attribute("VALSOU")
        found.append(layer.geometries[np.isnan(valsou) | (valsou < vessel.required_depth_m)])
    lnd = chart.layer("LNDARE")
    found.append(lnd.geometries[shapely.get_dimensions(lnd.geometries) < 2])
    hz = to_m(np.concatenate(found))
    hz = hz[shapely.intersects(hz, clip)]
    hazards = shapely.union_all(shapely.buffer(hz, max(vessel.hazard_clearance_m, 1.0), quad_segs=4))
    water = shapely.make_valid(shapely.difference(shapely.difference(water, land), hazards))
    return NavigableArea(frame, water, land, hazards, coverage)


def child(mode: str, paths: list[str], side: str) -> None:
    t0 = time.perf_counter()
    import shapely

    from usvmission.charts.reader import read_chart
    from usvmission.grid.costs import build_environment
    from usvmission.grid.hexgrid import HexGrid
    from usvmission.grid.model import build_model, frame_for
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    vessel = VesselProfile(draft_m=2.0, under_keel_m=0.5, hazard_clearance_m=20.0)
    hex_side = parse_hex_side(side)
    t1 = time.perf_counter()
    if mode == "old":
        chart = read_chart(paths, classes=OLD_CLASSES, quilting=False)
        frame = frame_for(tuple(float(v) for v in shapely.bounds(chart.coverage())), hex_side)  # type: ignore[arg-type]
        area = old_area(chart, vessel, frame)
        grid = HexGrid.covering(tuple(float(v) for v in shapely.bounds(area.coverage)), hex_side.value, frame)  # type: ignore[arg-type]
        env = build_environment(area, grid)
    elif mode == "new":
        chart = read_chart(paths)
        env = build_model(chart, vessel, hex_side).env
    else:  # quilted or merged: the cells lie on two continents; one model round each overlap
        chart = read_chart(paths, quilting=(mode == "quilted"))
        envs = [build_model(chart, vessel, hex_side, box).env for box in QUILT_BOXES]
        env = max(envs, key=lambda e: e.grid.size)
        env = type(env)(env.grid, np.concatenate([e.navigable.ravel() for e in envs]), env.blocked_neighbours)
    t2 = time.perf_counter()
    import resource

    print(json.dumps({"import_s": t1 - t0, "build_s": t2 - t1, "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                      "cells": int(env.navigable.size), "navigable": int(env.navigable.sum())}))


def run(mode: str, paths: list[str], side: str) -> dict[str, float]:
    out = subprocess.run([sys.executable, __file__, "--child", mode, side, *paths], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def compare(label: str, new: str, base: str, paths: list[str], side: str, repeat: int) -> float:
    runs: dict[str, list[dict[str, float]]] = {new: [], base: []}
    for _ in range(repeat):
        for mode in (base, new):
            runs[mode].append(run(mode, paths, side))
    t_new = [r["build_s"] for r in runs[new]]
    t_base = [r["build_s"] for r in runs[base]]
    m_new = max(r["rss_mb"] for r in runs[new])
    m_base = max(r["rss_mb"] for r in runs[base])
    ratio = float(np.median(t_new) / np.median(t_base))
    print(f"{label:38s} {side:>6s} cells {runs[new][0]['cells']:>9,d}  {base} {np.median(t_base):5.2f} s (worst {max(t_base):5.2f})"
          f"  {new} {np.median(t_new):5.2f} s (worst {max(t_new):5.2f})  time x{ratio:.2f}  RSS {m_base:5.0f} -> {m_new:5.0f} MB"
          f" (x{m_new / m_base:.2f})  navigable {runs[base][0]['navigable']:,d} -> {runs[new][0]['navigable']:,d}")
    return ratio


def main() -> None:
    args = [a for a in sys.argv[1:] if not a.startswith("--repeat")]
    repeat = next((int(a.split("=")[1]) for a in sys.argv[1:] if a.startswith("--repeat=")), 3)
    parts = args or ["rules", "quilt"]
    print(f"fresh process per build, median of {repeat}, {cpu_note()}")
    if "rules" in parts:
        print("\n== chart-safety rules: new build / previous build (budget <= 2x) ==")
        worst = 0.0
        for name in ("US4MD81M.000", "US5WA22M.000"):
            for side in ("50 m", "15 m"):
                worst = max(worst, compare(name, "new", "old", [str(cell(name))], side, repeat))
        print(f"worst time ratio x{worst:.2f} (budget x2.00)")
    if "quilt" in parts:
        print("\n== quilting: catalogue + quilting + model / the same cells merged ==")
        cell("US5MD1MC.000")
        paths = [str(SHARED / "S64_2_1_1" / "ENC_ROOT"), str(SHARED / "US4MD81M.000"), str(SHARED / "US5MD1MC.000")]
        compare("exchange set + US4MD81M + US5MD1MC", "quilted", "merged", paths, "50 m", repeat)


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        child(sys.argv[2], sys.argv[4:], sys.argv[3])
    else:
        main()
