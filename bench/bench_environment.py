"""
Environment model on a real cell at about 1e5, 1e6 and 1e7 cells: time per phase and peak memory per
cell, against a plain baseline measured in the same run (centre-only point-in-polygon labelling with
shapely's vectorised contains_xy). Targets: 1e6 cells in < 5 s and < 100 bytes per cell.

Each size runs in a fresh process so that its peak memory is its own.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time

from common import ROOT, cell, cpu_note, rss_mb, side_for_cells

CELL = "US4MD81M.000"


def one(n_cells: float) -> dict:  # type: ignore[type-arg]
    import numpy as np
    import shapely

    from usvmission.charts.navigable import navigable_area
    from usvmission.charts.reader import read_chart
    from usvmission.grid.costs import build_environment
    from usvmission.grid.hexgrid import HexGrid
    from usvmission.grid.model import frame_for
    from usvmission.units import HexSide
    from usvmission.vessel import VesselProfile

    t0 = time.perf_counter()
    chart = read_chart(cell(CELL))
    t1 = time.perf_counter()
    box = tuple(float(v) for v in shapely.bounds(chart.coverage()))
    frame = frame_for(box, HexSide(50, "m"))  # type: ignore[arg-type]
    area = navigable_area(chart, VesselProfile(), frame)
    t2 = time.perf_counter()
    warm = HexGrid.covering(tuple(float(v) for v in shapely.bounds(area.coverage)), side_for_cells(area, 2e3), frame)  # type: ignore[arg-type]
    build_environment(area, warm)  # load the compiled kernels before timing
    side = side_for_cells(area, n_cells)
    grid = HexGrid.covering(tuple(float(v) for v in shapely.bounds(area.coverage)), side, frame)  # type: ignore[arg-type]
    base_rss = rss_mb()
    env = build_environment(area, grid)
    peak = rss_mb()
    # baseline in the same run: centre-only labelling with shapely
    shapely.prepare(area.water)
    tb = time.perf_counter()
    rows = np.arange(grid.nrows)
    cx = grid.row_x0(rows)[:, None] + grid.step * np.arange(grid.ncols)[None, :]
    cy = np.broadcast_to(grid.centre(rows, 0)[1][:, None], cx.shape)
    centre_only = shapely.contains_xy(area.water, cx, cy)
    t_base = time.perf_counter() - tb
    ours = env.timings_s["label"] + env.timings_s["weight"]
    return {
        "cells": grid.size, "side_m": round(side, 2), "read_s": t1 - t0, "area_s": t2 - t1,
        "label_s": env.timings_s["label"], "weight_s": env.timings_s["weight"], "model_s": ours,
        "baseline_centre_only_s": t_base, "ratio_to_baseline": ours / t_base,
        "bytes_per_cell": max(peak - base_rss, 0) * 1024 * 1024 / grid.size,
        "stricter_than_centre_only": int((centre_only & ~env.navigable).sum()),
    }


def main() -> None:
    if len(sys.argv) > 1:
        print(json.dumps(one(float(sys.argv[1]))))
        return
    print(f"bench_environment: {CELL}, {cpu_note()}")
    print(f"{'cells':>10} {'side m':>8} {'area s':>7} {'label s':>8} {'weight s':>8} {'model s':>8} "
          f"{'centre-only s':>13} {'ratio':>6} {'B/cell':>7}")
    for n in (1e5, 1e6, 1e7):
        out = subprocess.run([sys.executable, __file__, str(n)], capture_output=True, text=True, cwd=ROOT, check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"{r['cells']:>10} {r['side_m']:>8} {r['area_s']:>7.2f} {r['label_s']:>8.3f} {r['weight_s']:>8.3f} "
              f"{r['model_s']:>8.3f} {r['baseline_centre_only_s']:>13.3f} {r['ratio_to_baseline']:>6.2f} "
              f"{r['bytes_per_cell']:>7.1f}")
    print("targets: 1e6 cells in < 5 s, < 100 bytes/cell (model = exact any-part labelling + eq. 2 weights)")


if __name__ == "__main__":
    main()
