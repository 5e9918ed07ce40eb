"""`usvmission route` on the demo chart and a real cell."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import DEMO_CHART, ROOT, shared_cell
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


def test_the_same_spec_planned_ten_times_gives_the_same_mission_files(tmp_path: Path) -> None:
    """
    Issue 30: one answer for one question. Task points inside the Naval Research Laboratory's entry-restricted
    area (US4MD81M), where the threads of the cost network all ask for the penalty-depth field at once, planned
    10 times from scratch (no cache): the mission files are the same bytes every time, the GeoJSON the same
    geometry (only its timings differ).
    """
    chart = shared_cell("US4MD81M.000")
    spec = tmp_path / "nrl.toml"
    points = [("start", 38.640, -76.470), ("goal", 38.690, -76.455)]
    tasks = [("a", 38.655, -76.462), ("b", 38.675, -76.470), ("c", 38.665, -76.452), ("d", 38.685, -76.465)]
    text = f'name = "nrl"\ncharts = ["{chart}"]\n[vessel]\ndraft_m = 2.0\nhazard_clearance_m = 20\n'
    text += '[grid]\nhex_side = "15 m"\n'
    text += "".join(f"[{n}]\nlat = {lat}\nlon = {lon}\n" for n, lat, lon in points)
    text += "".join(f'[[task]]\nname = "{n}"\nlat = {lat}\nlon = {lon}\n' for n, lat, lon in tasks)
    spec.write_text(text)
    runs = []
    for k in range(10):
        out = tmp_path / f"run{k}"
        assert main(["plan", str(spec), "-o", str(out), "--no-cache"]) == 0
        files = {ext: (out / f"nrl.{ext}").read_bytes() for ext in ("plan", "waypoints", "param")}
        shapes = [f["geometry"] for f in json.loads((out / "nrl.geojson").read_text())["features"]]
        runs.append((files, shapes))
    first = runs[0]
    assert len(first[0]["plan"]) > 0 and len(first[1]) > 0
    for files, shapes in runs[1:]:
        assert files == first[0]
        assert shapes == first[1]


def test_a_route_can_be_checked_exported_and_flown(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """
    Issue 31: `route -o` writes the mission files as `plan` does (.plan with its fence, .waypoints, .param,
    .gpx), and every command that reads a route reads our own GeoJSON too: `check` of it is clean, `export` of it
    gives the same waypoints as the .plan, and a GeoJSON with no route in it is one line naming why.
    """
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.formats.qgc_plan import read_plan

    stem = tmp_path / "r"
    assert main(["route", str(DEMO_CHART), *PAPER_PAIR, "-o", str(stem)]) == 0
    out = capsys.readouterr().out
    assert "unnavigable cells beside the path (the paper's 'potential hazards'" in out
    for ext in ("geojson", "png", "plan", "waypoints", "param", "gpx"):
        assert (tmp_path / f"r.{ext}").exists(), ext
    plan = read_plan(tmp_path / "r.plan")
    assert plan.fence and plan.rally
    assert "FENCE_ENABLE" in (tmp_path / "r.param").read_text()
    from_geojson = read_mission_file(str(tmp_path / "r.geojson"))
    assert [(round(w.lat_deg, 6), round(w.lon_deg, 6)) for w in from_geojson.waypoints()] == \
           [(round(w.lat_deg, 6), round(w.lon_deg, 6)) for w in plan.waypoints()]
    assert main(["check", str(tmp_path / "r.geojson"), str(DEMO_CHART)]) == 0
    assert main(["export", str(tmp_path / "r.geojson"), "--format", "waypoints", "-o", str(tmp_path / "e.waypoints")]) == 0
    capsys.readouterr()
    empty = tmp_path / "empty.geojson"
    empty.write_text('{"type": "FeatureCollection", "features": []}')
    assert main(["check", str(empty), str(DEMO_CHART)]) == 1
    line = capsys.readouterr().err.strip()
    assert line.startswith("error: PlanFormatError:") and "mission or route GeoJSON" in line and "\n" not in line
    bad = tmp_path / "bad.geojson"  # a waypoint index that is not a number, a feature that is not an object
    bad.write_text('{"type": "FeatureCollection", "features": [{"properties": {"kind": "waypoint", "index": "x"}, '
                   '"geometry": {"type": "Point", "coordinates": [1, 2]}}, 5]}')
    assert main(["upload", "--connect", "udpout:127.0.0.1:9", str(bad)]) == 1
    line = capsys.readouterr().err.strip()
    assert line.startswith("error: PlanFormatError:") and "malformed" in line and "\n" not in line


def test_a_fleet_spec_writes_a_mission_for_each_boat_and_the_fleet_report(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """`plan missions/fleet.toml`: NAME-BOAT.plan etc. for each boat, each its own fence and speed; NAME.json's
    fleet section with the makespan, every pair's nearest approach (none under the separation) and each boat's share."""
    from usvmission.mission.formats.qgc_plan import read_plan

    out = tmp_path / "fleet"
    assert main(["plan", str(ROOT / "missions" / "fleet.toml"), "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    fleet = report["fleet"]
    assert [b["name"] for b in fleet["boats"]] == ["alpha", "bravo", "charlie"]
    assert fleet["nearest_approach_m"] >= fleet["separation_m"] + 2 * fleet["track_error_m"] and len(fleet["pairs"]) == 3
    assert fleet["separation_m"] == 30.0 and fleet["slack_s"] == 30.0
    assert fleet["makespan_s"] == pytest.approx(max(b["duration_s"] + b["wait_s"] for b in fleet["boats"]), abs=0.2)
    lines = [(ln["survey"], ln["line"]) for b in fleet["boats"] for ln in b["survey_lines"]]
    assert len(lines) == len(set(lines)) > 10
    for b in fleet["boats"]:
        mission = read_plan(out / f"fleet-{b['name']}.plan")
        assert mission.fence and mission.cruise_speed_mps == b["speed_mps"] and b["alarms"] == 0
        assert (out / f"fleet-{b['name']}.waypoints").exists() and (out / f"fleet-{b['name']}.param").exists()
    assert json.loads((out / "fleet.json").read_text())["fleet"]["makespan_s"] == fleet["makespan_s"]
    picture = Path(report["files"]["picture"])  # every boat's route over the chart, and where two come nearest
    assert picture == out / "fleet.png" and picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
