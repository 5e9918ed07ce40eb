"""The whole job on the paper's scenario: `usvmission plan missions/paper.toml`."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import shapely

from tests.conftest import ROOT
from usvmission.cli.main import main

PAPER = ROOT / "missions" / "paper.toml"


@pytest.fixture(scope="module")
def paper_plan(tmp_path_factory):  # type: ignore[no-untyped-def]
    out = tmp_path_factory.mktemp("paper")
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["plan", str(PAPER), "-o", str(out), "--json"])
    assert code == 0
    return out, json.loads(buf.getvalue())


def test_plan_json(paper_plan) -> None:  # type: ignore[no-untyped-def]
    """Order, distance, legs, matrix, solver and timings are reported; every task is visited once."""
    _, data = paper_plan
    assert data["order"][0] == "start" and data["order"][-1] == "goal"
    assert sorted(data["order"][1:-1]) == [str(k) for k in range(1, 9)]
    assert data["solver"] == "exact" and data["aco_length"] >= data["tour_length"] - 1e-9
    assert len(data["legs"]) == 9 and len(data["matrix"]["names"]) == 10
    assert data["distance_nmi"] == pytest.approx(sum(leg["distance_nmi"] for leg in data["legs"]), rel=1e-3)
    assert {"chart", "grid", "network", "tour"} <= set(data["timings_s"])


def test_plan_files_and_route_safety(paper_plan) -> None:  # type: ignore[no-untyped-def]
    """The route is inside navigable water; pictures of Fig. 14 and Fig. 15 are written."""
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.spec import load_spec

    out, data = paper_plan
    for name in ("paper.png", "paper_aco.png", "paper.geojson", "paper.json"):
        assert (out / name).stat().st_size > 1000
    spec = load_spec(PAPER)
    model = build_model(read_chart(spec.charts), spec.vessel, spec.hex_side)
    gj = json.loads((out / "paper.geojson").read_text())
    line = next(f for f in gj["features"] if f["properties"]["kind"] == "mission_route")
    lonlat = line["geometry"]["coordinates"]
    xy = [tuple(float(v) for v in model.frame.to_xy(lon, lat)) for lon, lat in lonlat]
    assert shapely.covers(model.area.water, shapely.LineString(xy))


@pytest.mark.parametrize(
    "text, needle",
    [
        ("name = 'x'\n", "charts"),
        ("charts = ['../charts/demo']\n[start]\nlat = 1\n", "[start] `lon` is missing"),
        ("charts = ['../charts/demo']\nfoo = 1\n", "unknown key"),
        ("charts = ['../charts/demo'\n", "not valid TOML"),
        ("charts = ['../charts/demo']\n[tour]\nsolver = 'magic'\n", "solver"),
        ("charts = ['../charts/demo']\n[start]\nlat = 21.70\nlon = 112.736\n[goal]\nlat = 21.9256\nlon = 112.8218\n", "on land"),
    ],
)
def test_bad_specs(tmp_path: Path, capsys, text: str, needle: str) -> None:  # type: ignore[no-untyped-def]
    """Malformed specs and points on land: one line, exit 1."""
    (tmp_path / "m").mkdir()
    spec = tmp_path / "m" / "s.toml"
    spec.write_text(text.replace("../charts/demo", str(ROOT / "charts" / "demo")))
    assert main(["plan", str(spec), "-o", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1


def test_task_in_a_closed_basin_is_named() -> None:
    """A task point in a lake with no way out: the cost network raises NoPathError naming it."""
    from shapely.geometry import Point as P
    from shapely.geometry import box

    from usvmission.charts.chart import Chart
    from usvmission.errors import NoPathError
    from usvmission.grid.model import build_model
    from usvmission.routing.network import Point, build_network
    from usvmission.units import HexSide
    from usvmission.vessel import VesselProfile

    sea = box(0.0, 0.0, 0.1, 0.1)
    ring = P(0.05, 0.05).buffer(0.03).difference(P(0.05, 0.05).buffer(0.02))
    chart = Chart.from_geometries({
        "M_COVR": [(sea, {"CATCOV": 1})], "DEPARE": [(sea, {"DRVAL1": 10.0, "DRVAL2": 20.0})], "LNDARE": [(ring, {})],
    })
    model = build_model(chart, VesselProfile(), HexSide(100, "m"))
    pts = [Point("start", 0.01, 0.01), Point("lake", 0.05, 0.05), Point("goal", 0.09, 0.09)]
    with pytest.raises(NoPathError, match="lake"):
        build_network(model, pts)


def _survey_spec(tmp_path, survey: str) -> object:  # type: ignore[no-untyped-def]
    from tests.conftest import DEMO_CHART
    from usvmission.spec import load_spec

    spec = tmp_path / "survey.toml"
    spec.write_text(f"""name = "svdemo"
charts = ["{DEMO_CHART}"]
[grid]
hex_side = "100 m"
[start]
lat = 21.83
lon = 112.663
[[task]]
name = "t1"
lat = 21.81
lon = 112.675
[[survey]]
{survey}
[goal]
lat = 21.80
lon = 112.69
""")
    return load_spec(spec)


def test_a_survey_is_toured_with_the_tasks_and_sailed_line_by_line(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import shapely

    from usvmission.mission.export import mission_from_plan
    from usvmission.mission.items import MissionParams
    from usvmission.planner import plan

    spec = _survey_spec(tmp_path, 'name = "box"\narea = "' + str(ROOT / "missions" / "survey-demo.geojson") +
                        '"\nline_spacing_m = 60')
    result = plan(spec)  # type: ignore[arg-type]
    assert [s.name for s in result.surveys] == ["box"] and "box" in result.order_names
    survey = result.surveys[0]
    assert survey.coverage >= 0.99 and len(survey.lines) >= 5
    route = shapely.LineString(result.route.xy)
    for a, b in survey.lines:  # every line is sailed as part of the joined route
        assert shapely.distance(route, shapely.Point(*a)) < 1e-6 and shapely.distance(route, shapely.Point(*b)) < 1e-6
    assert result.check is not None and result.check.alarms == []
    mission, _ = mission_from_plan(result, MissionParams())
    assert len(mission.waypoints()) >= 2 * len(survey.lines)
    assert "box" in mission.task_items


@pytest.mark.parametrize(("survey", "why"), [
    ('name = "s"\nline_spacing_m = 20', "give `polygon"),
    ('name = "s"\npolygon = [[21.8, 112.66], [21.81, 112.66], [21.81, 112.67], [21.8, 112.66]]\nline_spacing_m = 0', "line_spacing_m must be > 0"),
    ('name = "s"\npolygon = [[21.8, 112.66], [21.81, 112.66], [21.81, 112.67], [21.8, 112.66]]\nswath_angle_deg = 120\noverlap = 1.5', "overlap"),
    ('name = "s"\narea = "missing.geojson"\nline_spacing_m = 20', "cannot read"),
    ('name = "t1"\npolygon = [[21.8, 112.66], [21.81, 112.66], [21.81, 112.67], [21.8, 112.66]]\nline_spacing_m = 20', "unique"),
    ('name = "s"\npolygon = [[21.8, 112.66], [21.81, 112.66], [21.81, 112.67], [21.8, 112.66]]\nline_spacing_m = 20\n'
     'heading_deg = "north"', "must be degrees true, \"auto\" or \"contour\""),
    ('name = "s"\npolygon = [[21.8, 112.66], [21.81, 112.66], [21.81, 112.67], [21.8, 112.66]]\nline_spacing_m = 20\n'
     'line_start = "DO_JUMP,1"', "the command is one of DO_SET_RELAY"),
    ('name = "s"\npolygon = [[21.8, 112.66], [21.81, 112.66], [21.81, 112.67], [21.8, 112.66]]\nline_spacing_m = 20\n'
     'perimeter = "yes"', "`perimeter` must be true or false"),
])
def test_bad_survey_tables_name_the_survey_and_the_cause(tmp_path, survey: str, why: str) -> None:  # type: ignore[no-untyped-def]
    from usvmission.errors import SpecError

    with pytest.raises(SpecError, match=why):
        _survey_spec(tmp_path, survey)


def test_plan_puts_the_sensor_on_along_the_lines_and_splits_over_the_item_limit(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.mavenums import MavCmd

    spec = tmp_path / "survey.toml"
    _survey_spec(tmp_path, 'name = "box"\narea = "' + str(ROOT / "missions" / "survey-demo.geojson") +
                 '"\nline_spacing_m = 60\nline_start = "DO_SET_RELAY,0,1"\nline_end = "DO_SET_RELAY,0,0"')
    text = spec.read_text()
    out = tmp_path / "whole"
    assert main(["plan", str(spec), "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    whole = read_mission_file(str(out / "svdemo.plan"))
    on = [k for k, it in enumerate(whole.items) if it.command == MavCmd.DO_SET_RELAY and it.param2 == 1]
    off = [k for k, it in enumerate(whole.items) if it.command == MavCmd.DO_SET_RELAY and it.param2 == 0]
    assert len(on) == len(off) == report["survey"][0]["lines"]
    # the sensor runs along exactly the lines: from each line's first waypoint to its last
    import numpy as np

    from usvmission.geo import geodesic_length_m

    logged = 0.0
    for a, b in zip(on, off):
        assert a < b and all(it.command == MavCmd.NAV_WAYPOINT for it in whole.items[a + 1:b])
        pts = [whole.items[a - 1]] + [it for it in whole.items[a + 1:b] if it.command == MavCmd.NAV_WAYPOINT]
        logged += geodesic_length_m(np.array([p.lon_deg for p in pts]), np.array([p.lat_deg for p in pts]))
    assert logged == pytest.approx(report["survey"][0]["line_length_m"], rel=0.02)
    spec.write_text(text.replace('hex_side = "100 m"', 'hex_side = "100 m"\n[mission]\nitem_limit = 12'))
    out = tmp_path / "split"
    assert main(["plan", str(spec), "-o", str(out)]) == 0
    assert "missions" in capsys.readouterr().err
    parts = [read_mission_file(str(p)) for p in sorted(out.glob("svdemo-*.plan"), key=lambda p: int(p.stem.split("-")[-1]))]
    assert len(parts) >= 2 and all(len(m.items) <= 12 for m in parts)
    assert [(w.x, w.y) for m in parts for w in m.waypoints()] == [(w.x, w.y) for w in whole.waypoints()]
    for a, b in zip(parts[:-1], parts[1:]):
        assert (round(b.home_lat_deg, 7), round(b.home_lon_deg, 7)) == (a.waypoints()[-1].lat_deg, a.waypoints()[-1].lon_deg)


def test_the_tour_weighs_a_survey_by_where_it_is_entered_and_where_it_is_left() -> None:
    import numpy as np

    from usvmission.planner import survey_order
    from usvmission.tour.solve import TourParams, solve_tour

    # points on a line: start 0 at x=0, task at x=10, survey entered at x=1 and left at x=9, goal at x=10.5;
    # by its entry alone the survey is near the start and the task far; left at 9 it must come before the task
    x = {0: 0.0, 1: 10.0, 2: 1.0, 3: 9.0, 4: 10.5}
    full = np.array([[abs(x[i] - x[j]) for j in range(5)] for i in range(5)])
    matrix, nodes = survey_order(full, [2], [3])
    assert nodes == [0, 1, 2, 4]
    assert matrix[2, 1] == full[3, 1] and matrix[0, 2] == full[0, 2]
    tour = solve_tour(matrix, 0, 3, TourParams(solver="exact"), 0)
    assert [nodes[k] for k in tour.order] == [0, 2, 1, 4]
    assert tour.length == pytest.approx(full[0, 2] + full[3, 1] + full[1, 4])


def test_a_plan_with_a_tide_crosses_the_bank_the_plan_at_datum_goes_round(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from dataclasses import replace

    from tests.conftest import shared_cell
    from usvmission.spec import load_spec

    spec = tmp_path / "bank.toml"
    spec.write_text(f"""name = "bank"
charts = ["{shared_cell('US5AK3MM.000')}"]
[vessel]
hazard_clearance_m = 15
[start]
lat = 56.0656745
lon = -132.4751549
[goal]
lat = 56.0650889
lon = -132.4675566
[tide]
file = "{ROOT / 'charts' / 'tides' / 'point-harrington.json'}"
depart = "2026-12-21T19:00Z"
""")
    from usvmission.planner import plan

    tidal = plan(load_spec(spec))
    at_datum = plan(replace(load_spec(spec), tide_file=None, depart_s=None))
    assert tidal.tide is not None and tidal.tide["datum"] == "MLLW" and float(tidal.tide["tide_m_added"]) > 4  # type: ignore[arg-type]
    assert tidal.spec.vessel.tide_m > 4 and at_datum.tide is None and at_datum.spec.vessel.tide_m == 0
    assert tidal.route.distance_nmi < 0.9 * at_datum.route.distance_nmi
    assert tidal.check is not None and not tidal.check.alarms


def test_a_tide_table_needs_its_file_and_departure(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from usvmission.errors import SpecError
    from usvmission.spec import load_spec

    text = (ROOT / "missions" / "paper.toml").read_text()
    path = tmp_path / "s.toml"
    for table, why in (('[tide]\nfile = "x.json"\n', "needs both `file`"),
                       ('[tide]\nfile = "x.json"\ndepart = "2026-12-21T14:30"\n', "has no time zone")):
        path.write_text(text + "\n" + table)
        with pytest.raises(SpecError, match=why):
            load_spec(path)


def test_a_current_makes_the_mission_longer_or_shorter_and_the_etas_add_up(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from dataclasses import replace

    from usvmission.output.report import plan_report
    from usvmission.planner import plan
    from usvmission.spec import load_spec
    from usvmission.tide.current import constant_current

    text = PAPER.read_text().replace("../charts/demo", str(ROOT / "charts" / "demo"))
    path = tmp_path / "paper.toml"
    path.write_text(text + '\n[current]\nspeed_mps = 0.8\ntoward_deg = 200\n')
    spec = load_spec(path)
    assert spec.current is not None and spec.current.name == "0.8 m/s toward 200 deg"
    result = plan(spec)
    report = plan_report(result)
    still = report["current"]["still_water_duration_s"]
    assert report["current"]["duration_s"] == pytest.approx(result.duration_s, abs=0.1) and result.duration_s != still
    etas = [e["after_s"] for e in report["eta"]]
    assert all(b >= a for a, b in zip(etas, etas[1:])) and len(etas) == len(result.route.lonlat) - 1
    last_hold = result.route.stops[max(result.route.stops)].dwell_s
    assert etas[-1] + last_hold == pytest.approx(result.duration_s, abs=0.5)
    # a current that sets the same everywhere costs time on a tour that comes back round (it helps one way only)
    back = replace(result, spec=replace(result.spec, current=constant_current(0.0, 0.0)))
    assert back.duration_s == pytest.approx(still, rel=1e-6)


def test_a_strong_current_along_the_lines_turns_them_across_it_where_that_is_sooner(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from usvmission.planner import plan

    results = {}
    for current in ("", "[current]\nspeed_mps = 1.8\ntoward_deg = 90\n"):
        spec = _survey_spec(tmp_path, 'name = "box"\narea = "' + str(ROOT / "missions" / "survey-demo.geojson") +
                            '"\nline_spacing_m = 60\n')
        if current:
            from usvmission.spec import load_spec

            path = tmp_path / "survey.toml"
            path.write_text(path.read_text() + current)
            spec = load_spec(path)
        results[bool(current)] = plan(spec)  # type: ignore[arg-type]
    still, moving = results[False].surveys[0], results[True].surveys[0]
    assert still.current_choice is None and still.heading_deg == pytest.approx(90.0)  # east-west lines, fewest
    choice = moving.current_choice
    assert choice is not None and choice["kept"] == "across the current" and moving.heading_deg == pytest.approx(0.0)
    assert choice["across_current_s"] < choice["fewest_lines_s"]  # type: ignore[operator]
