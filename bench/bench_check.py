"""
Route check speed (issue 13): ``check`` of the paper's mission on the demo chart and of a 650-item mission on
US4MD81M, time per leg, each in a fresh process as a user runs it (chart reading included and reported apart).

The 650-item mission is a real planned route on US4MD81M (a long pair round Kent Island) cut into 649 legs.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from common import ROOT, cell, cpu_note

from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_for_points
from usvmission.routing.route import plan_route
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile


def waypoints_file(path: Path, points: list[tuple[float, float]]) -> Path:
    lines = ["QGC WPL 110", f"0\t1\t0\t16\t0\t0\t0\t0\t{points[0][0]:.8f}\t{points[0][1]:.8f}\t0\t1"]
    lines += [f"{k}\t0\t3\t16\t0\t0\t0\t0\t{lat:.8f}\t{lon:.8f}\t0\t1" for k, (lat, lon) in enumerate(points[1:], 1)]
    path.write_text("\n".join(lines) + "\n")
    return path


def long_route() -> list[tuple[float, float]]:
    chart = read_chart(cell("US4MD81M.000"))
    vessel = VesselProfile(draft_m=2.0, hazard_clearance_m=20.0)
    a, b = (38.96, -76.42), (38.66158, -76.464669)
    model, route = build_for_points(chart, vessel, parse_hex_side("50 m"), [a, b], lambda m: plan_route(m, a, b))
    ll = route.lonlat
    seg = np.cumsum(np.r_[0.0, np.hypot(*np.diff(ll, axis=0).T)])
    t = np.linspace(0.0, seg[-1], 650)  # 650 points along the safe route: 649 legs
    return [(float(np.interp(x, seg, ll[:, 1])), float(np.interp(x, seg, ll[:, 0]))) for x in t]


def run_check(route: Path, chart: Path, extra: list[str]) -> tuple[float, dict]:  # type: ignore[type-arg]
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "usvmission", "check", str(route), str(chart), "--json", *extra],
                         capture_output=True, text=True, cwd=ROOT)
    wall = time.perf_counter() - t0
    if out.returncode not in (0, 4):
        sys.exit(out.stderr)
    return wall, json.loads(out.stdout)


def main() -> None:
    print(f"check, fresh process each, median of 3, {cpu_note()}")
    with tempfile.TemporaryDirectory() as tmp:
        cases = [("paper mission, demo chart", ROOT / "missions" / "paper" / "paper.plan", ROOT / "charts" / "demo", []),
                 ("650 items, US4MD81M", waypoints_file(Path(tmp) / "long.waypoints", long_route()), cell("US4MD81M.000"),
                  ["--draft-m", "2", "--hazard-clearance-m", "20"])]
        for label, route, chart, extra in cases:
            walls, data = [], {}
            for _ in range(3):
                wall, data = run_check(route, chart, extra)
                walls.append(wall)
            legs = int(data["legs"])
            print(f"  {label:28s} {legs:4d} legs: {np.median(walls):5.2f} s (worst {max(walls):5.2f}), "
                  f"{np.median(walls) / legs * 1e3:6.1f} ms a leg; {len(data['alarms'])} alarms, "
                  f"{len(data['warnings'])} warnings")


if __name__ == "__main__":
    main()
