"""
Picture benchmark (issue 17, bounded outputs): the grid picture of US5WA22M drawn one polygon per cell (the way
small grids are drawn, and how every grid was drawn before) against the screen-resolution raster, on the same
model in the same run; then the raster alone at 1e7 cells. Each case runs in its own process (time, max RSS).

    python bench/bench_pictures.py
"""

from __future__ import annotations

import json
import subprocess
import sys

from common import ROOT, cell, cpu_note

CASE = """
import json, resource, sys, tempfile, time
sys.path.insert(0, {root!r})
from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_model
from usvmission.output import plot
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile
model = build_model(read_chart({chart!r}), VesselProfile(draft_m=2, hazard_clearance_m=20), parse_hex_side({side!r}))
plot._MAX_POLYGONS = {limit}
t0 = time.perf_counter()
plot.grid_picture(model, tempfile.mktemp(suffix=".png"))
print(json.dumps({{"cells": model.grid.size, "s": time.perf_counter() - t0,
                  "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}}))
"""


def run(side: str, polygons: bool) -> dict[str, float]:
    code = CASE.format(root=str(ROOT), chart=str(cell("US5WA22M.000")), side=side, limit=10**12 if polygons else 0)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=1800)
    return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def main() -> None:
    print(f"bench_pictures: grid picture of US5WA22M, {cpu_note()}")
    poly, raster = run("20 m", True), run("20 m", False)
    print(f"{poly['cells']:>10.3g} cells: one polygon per cell {poly['s']:6.2f} s {poly['rss_mb']:6.0f} MB | "
          f"raster {raster['s']:5.2f} s {raster['rss_mb']:5.0f} MB | time ratio polygons/raster {poly['s'] / raster['s']:.1f}")
    for side in ("2.2 m", "1.05 m"):
        r = run(side, False)
        print(f"{r['cells']:>10.3g} cells: raster {r['s']:5.2f} s, process max RSS {r['rss_mb']:.0f} MB (targets 20 s, 2 GB at 1e7)")


if __name__ == "__main__":
    main()
