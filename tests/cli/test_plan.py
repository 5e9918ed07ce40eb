"""`usvmission route` on the demo chart and a real cell."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import DEMO_CHART, shared_cell
from usvmission.cli.main import main

PAPER_PAIR = ["--from", "21.83,112.663", "--to", "21.664787,112.753098"]


def test_route_json_keys_and_outputs(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """--json has the Table 2 metrics, waypoints, turns and timings; -o writes GeoJSON and PNG."""
    out = tmp_path / "r"
    code = main(["route", str(DEMO_CHART), *PAPER_PAIR, "--hex-side", "0.002 deg", "--json", "-o", str(out)])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    for key in ("distance_nmi", "waypoint_count", "traversed", "extended", "potential_hazards", "turning_times", "cells"):
        assert key in data
    assert set(data["timings_s"]) >= {"chart", "grid", "search", "smooth"}
    assert data["waypoints"][0] == [21.83, 112.663] and data["waypoints"][-1] == [21.664787, 112.753098]
    assert data["waypoint_count"] == len(data["waypoints"]) and len(data["turns"]) == data["turning_times"]
    assert data["potential_hazards"] == 0
    assert (tmp_path / "r.geojson").exists() and (tmp_path / "r.png").stat().st_size > 10_000


def test_smoothing_shortens_and_thins(capsys) -> None:  # type: ignore[no-untyped-def]
    """Raw hex paths are longer and have many more waypoints than smoothed ones."""
    main(["route", str(DEMO_CHART), *PAPER_PAIR, "--hex-side", "0.002 deg", "--json", "--no-smooth"])
    raw = json.loads(capsys.readouterr().out)
    main(["route", str(DEMO_CHART), *PAPER_PAIR, "--hex-side", "0.002 deg", "--json"])
    smooth = json.loads(capsys.readouterr().out)
    assert smooth["distance_nmi"] < raw["distance_nmi"]
    assert smooth["waypoint_count"] * 5 < raw["waypoint_count"]


@pytest.mark.shared
def test_route_on_real_cell(capsys) -> None:  # type: ignore[no-untyped-def]
    """A route across Commencement Bay on US5WA22M at 25 m cells."""
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.routing.search import astar
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    path = str(shared_cell("US5WA22M.000"))
    model = build_model(read_chart(path), VesselProfile(), parse_hex_side("25 m"))
    cells = np.argwhere(model.env.navigable)
    rng = np.random.default_rng(5)
    a = tuple(int(v) for v in cells[rng.integers(len(cells))])
    for _ in range(50):  # a far cell in the same water body
        b = tuple(int(v) for v in cells[rng.integers(len(cells))])
        try:
            astar(model.env, a, b)
            break
        except Exception:
            continue
    (alon, alat), (blon, blat) = (model.frame.to_lonlat(*model.grid.centre(*c)) for c in (a, b))
    code = main(["route", path, "--from", f"{float(alat)},{float(alon)}", "--to", f"{float(blat)},{float(blon)}",
                 "--hex-side", "25 m", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    assert data["distance_nmi"] > 0 and data["potential_hazards"] == 0


@pytest.mark.parametrize(
    "args, needle",
    [
        (["--from", "21.70,112.736", "--to", "21.66,112.75"], "on land"),
        (["--from", "21.63,112.688", "--to", "21.66,112.75"], "charted depth"),
        (["--from", "21.0,112.0", "--to", "21.66,112.75"], "outside"),
        (["--from", "21.7905,112.6895", "--to", "21.66,112.75"], "UWTROC (danger), inside the 30 m clearance"),
    ],
)
def test_bad_points(capsys, args: list[str], needle: str) -> None:  # type: ignore[no-untyped-def]
    """Points on land, in shallows, off the chart: one line, exit 1."""
    code = main(["route", str(DEMO_CHART), *args, "--hex-side", "0.002 deg"])
    err = capsys.readouterr().err
    assert code == 1 and needle in err and err.count("\n") == 1
