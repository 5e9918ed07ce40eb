"""Route check: hand-drawn routes on the real cells raise the alarms an ECDIS would; planned routes pass."""

from __future__ import annotations

import functools
import json
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import DEMO_CHART, REAL_CELLS, shared_cell
from usvmission.charts.reader import read_chart
from usvmission.cli.main import main
from usvmission.errors import NoPathError
from usvmission.grid.model import build_model
from usvmission.routing.check import check_route
from usvmission.routing.route import plan_route
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile

VESSEL = VesselProfile(draft_m=2.0, under_keel_m=0.5, hazard_clearance_m=20.0, air_draft_m=3.0)
OPTS = ["--draft-m", "2", "--hazard-clearance-m", "20", "--air-draft-m", "3"]


@functools.lru_cache(maxsize=6)
def _chart(name: str):  # type: ignore[no-untyped-def]
    return read_chart(shared_cell(name))


def qgc_waypoints(path: Path, points: list[tuple[float, float]]) -> Path:
    """What QGroundControl writes: home at item 0 (frame 0), waypoints relative-altitude, a speed change."""
    lines = ["QGC WPL 110", f"0\t1\t0\t16\t0\t0\t0\t0\t{points[0][0]:.8f}\t{points[0][1]:.8f}\t0\t1",
             "1\t0\t3\t178\t1\t2.5\t-1\t0\t0\t0\t0\t1"]
    for k, (lat, lon) in enumerate(points[1:], 2):
        lines.append(f"{k}\t0\t3\t16\t0\t0\t0\t0\t{lat:.8f}\t{lon:.8f}\t10\t1")
    path.write_text("\n".join(lines) + "\n")
    return path


def _chart_says(cell: str, klass: str, a: tuple[float, float], b: tuple[float, float]) -> bool:
    """From GDAL's features alone: does the straight leg a -> b meet a feature of ``klass`` the rules object to?"""
    import math

    import pyogrio
    import shapely

    meta, _, wkb, values = pyogrio.raw.read(shared_cell(cell), layer=klass)
    fields = dict(zip(meta["fields"], values))
    geoms = shapely.from_wkb(wkb)
    leg = shapely.LineString([(a[1], a[0]), (b[1], b[0])])
    hit = shapely.intersects(geoms, leg)
    if klass == "BRIDGE":  # a part with no charted clearance, or one below 3 m air draft + 1 m margin
        clr = np.array([np.nan if v is None else float(v) for v in fields["VERCLR"]])
        hit &= np.isnan(clr) | (clr < 4.0)
    if klass == "TSSLPT":  # sailed more than 90 degrees against the lane's direction
        course = math.degrees(math.atan2((b[1] - a[1]) * math.cos(math.radians(a[0])), b[0] - a[0])) % 360
        hit &= np.array([abs((course - float(o) + 180) % 360 - 180) > 90 for o in fields["ORIENT"]])
    return bool(hit.any())


def _check_cli(capsys, route: Path, cell: str) -> tuple[int, dict]:  # type: ignore[no-untyped-def, type-arg]
    code = main(["check", str(route), str(shared_cell(cell)), *OPTS, "--json"])
    return code, json.loads(capsys.readouterr().out)


@pytest.mark.parametrize(("cell", "a", "b", "klass", "level"), [
    ("US5WA22M.000", (47.29865, -122.49985), (47.311995, -122.522885), "PONTON", "alarm"),  # across a pontoon
    ("US4MD81M.000", (38.99242, -76.3934), (38.998703, -76.388878), "BRIDGE", "alarm"),    # the Bay Bridge trestle
    ("US4MD81M.000", (38.660976, -76.473828), (38.66158, -76.464669), "MIPARE", "warning"),  # Naval Research Lab.
    ("US5WA22M.000", (47.32052, -122.44179), (47.3, -122.475), "TSSLPT", "alarm"),           # against the lane
])
def test_hand_drawn_legs_raise_the_expected_finding_and_replanned_pass(capsys, tmp_path: Path, cell: str,  # type: ignore[no-untyped-def]
                                                                       a: tuple[float, float], b: tuple[float, float],
                                                                       klass: str, level: str) -> None:
    assert _chart_says(cell, klass, a, b)  # the chart itself, read with GDAL, says the leg meets such a feature
    route = qgc_waypoints(tmp_path / "hand.waypoints", [a, b])
    code, data = _check_cli(capsys, route, cell)
    found = [f for f in data[f"{level}s"] if f["class"] == klass]
    assert found, data
    assert found[0]["leg"] == 2 and set(found[0]) >= {"class", "name", "rule", "leg", "lat", "lon", "distance_m"}
    assert code == (4 if data["alarms"] else 0)
    if klass == "TSSLPT":
        assert found[0]["attributes"]["ORIENT"] == 50.0
    # the same leg planned by `route` passes the check
    out = tmp_path / "planned"
    assert main(["route", str(shared_cell(cell)), "--from", f"{a[0]},{a[1]}", "--to", f"{b[0]},{b[1]}", *OPTS,
                 "--hex-side", "15 m", "--json"]) == 0
    planned = json.loads(capsys.readouterr().out)["waypoints"]
    qgc_waypoints(out.with_suffix(".waypoints"), [tuple(p) for p in planned])  # type: ignore[misc]
    code, data = _check_cli(capsys, out.with_suffix(".waypoints"), cell)
    assert code == 0 and data["alarms"] == [], data["alarms"]


@pytest.mark.parametrize("cell", REAL_CELLS)
def test_planned_routes_pass_the_check_on_every_real_cell(cell: str) -> None:
    chart = _chart(cell)
    model = build_model(chart, VESSEL, parse_hex_side("40 m"))
    rng = np.random.default_rng(3)
    rr, cc = np.nonzero(model.env.navigable)
    done = 0
    for _ in range(30):
        i, j = rng.integers(0, rr.size, 2)
        lon, lat = model.frame.to_lonlat(*model.grid.centre(np.array([rr[i], rr[j]]), np.array([cc[i], cc[j]])))
        try:
            route = plan_route(model, (float(lat[0]), float(lon[0])), (float(lat[1]), float(lon[1])))
        except NoPathError:
            continue
        report = check_route(chart, VESSEL, route.waypoints_latlon)
        assert report.alarms == [], [f.line() for f in report.alarms]
        done += 1
        if done == 3:
            break
    assert done == 3


def test_route_outside_every_chart_is_one_alarm_per_leg(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    route = qgc_waypoints(tmp_path / "far.waypoints", [(10.0, 10.0), (10.01, 10.0), (10.02, 10.01)])
    code = main(["check", str(route), str(DEMO_CHART), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 4 and [f["class"] for f in data["alarms"]] == ["M_COVR", "M_COVR"]


def test_bad_route_files_are_one_line_errors(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    empty = tmp_path / "empty.waypoints"
    empty.write_text("QGC WPL 110\n")
    assert main(["check", str(empty), str(DEMO_CHART)]) == 1
    err = capsys.readouterr().err
    assert "empty.waypoints" in err and err.count("\n") == 1
    bad = tmp_path / "bad.plan"
    bad.write_text("{not json")
    assert main(["check", str(bad), str(DEMO_CHART)]) == 1
    err = capsys.readouterr().err
    assert "bad.plan" in err and err.count("\n") == 1


def test_report_files_and_picture(tmp_path: Path) -> None:
    route = qgc_waypoints(tmp_path / "r.waypoints", [(21.83, 112.663), (21.70, 112.736)])  # over land on the demo
    assert main(["check", str(route), str(DEMO_CHART), "-o", str(tmp_path / "report")]) == 4
    data = json.loads((tmp_path / "report.json").read_text())
    assert any(f["class"] == "LNDARE" for f in data["alarms"])
    assert (tmp_path / "report.png").read_bytes()[:4] == b"\x89PNG"


def test_an_unset_home_at_zero_zero_is_not_a_point_of_the_route(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """QGC writes item 0 at 0, 0 when no home is set: the route starts at item 1 (one leg, not a leg from 0, 0)."""
    from usvmission.cli.main import main

    wp = tmp_path / "nohome.waypoints"
    wp.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t0\t0\t0\t1\n1\t0\t3\t16\t0\t0\t0\t0\t21.83\t112.663\t0\t1\n"
                  "2\t0\t3\t16\t0\t0\t0\t0\t21.71449\t112.573625\t0\t1\n")
    assert main(["check", str(wp), str(DEMO_CHART)]) == 4
    out = capsys.readouterr().out
    assert "1 leg, 8.5" in out and "M_COVR" not in out and "leg 2: LNDARE" in out


@pytest.mark.parametrize("cell", ["US5WA22M.000", "US4MD81M.000"])
def test_the_clearance_is_kept_to_a_tenth_of_a_metre(cell: str) -> None:
    """A leg passing a charted danger 19.9 m off at a 20 m clearance alarms; 20.1 m off it does not."""
    import shapely

    from usvmission.geo import metric_frame

    chart = _chart(cell)
    points = [(k, g) for k in ("WRECKS", "UWTROC", "OBSTRN") for g in chart.layer(k).of_dimension(0).geometries]
    tried = 0
    for klass, point in points:
        lon0, lat0 = shapely.get_coordinates(point)[0]
        frame = metric_frame(float(lon0), float(lat0))
        x0, y0 = frame.to_xy(lon0, lat0)

        def leg(offset_m: float) -> list[tuple[float, float]]:
            lon, lat = frame.to_lonlat([x0 - 80.0, x0 + 80.0], [y0 + offset_m, y0 + offset_m])  # an east-west leg passing north of it
            return [(float(lat[0]), float(lon[0])), (float(lat[1]), float(lon[1]))]

        if check_route(chart, VESSEL, leg(20.1)).alarms:
            continue  # something else is near: not a clean case
        near = check_route(chart, VESSEL, leg(19.9))
        assert near.area is not None
        here = near.area.frame.geometry_to_xy(point)
        if not any(shapely.distance(f.geometry, here) < 0.01 for f in near.area.features if f.object_class == klass):
            continue  # not a danger to this vessel (a wreck charted deep enough, say)
        assert [f.object_class for f in near.alarms] == [klass], [f.line() for f in near.alarms]
        assert abs(near.alarms[0].distance_m - 19.9) < 0.02
        assert near.as_dict()["tolerance_m"] <= 0.1
        tried += 1
        if tried == 2:
            break
    assert tried == 2


def test_route_wide_findings_name_no_leg_zero() -> None:
    """Zones of confidence and notes belong to the whole route: their line says no "leg 0" (a leg is 1 or more)."""
    from usvmission.routing.check import Finding

    whole = Finding("warning", "M_QUAL", "58408 m in zone of confidence B", 0, 38.93, -76.455, 0.0)
    one = Finding("alarm", "WRECKS", "within the 20 m clearance of a danger", 3, 38.93, -76.455, 12.0)
    assert "leg 0" not in whole.line() and whole.line().startswith("warning: M_QUAL: ")
    assert one.line().startswith("alarm: leg 3: WRECKS: ")


def test_survey_line_end_turns_are_judged_as_sailed(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """
    The Tacoma survey of issue 32 (off Ruston, lines 40 m apart), laid for a boat that turns in 2 m: its polyline
    keeps the clearance, but the U-turns a boat with a 20 m turn radius makes at the line ends near the piers do
    not. `check` says so, naming the turn; with --polyline-only it judges the legs alone, as before; open-water
    turns stay clean. (Laid for the 20 m boat itself, the survey plans its turns and `check` finds it clean:
    tests/routing/test_survey.py.)
    """
    cell = shared_cell("US5WA22M.000")
    area = tmp_path / "ruston.geojson"
    ring = [[-122.4620, 47.2740], [-122.4520, 47.2740], [-122.4520, 47.2800], [-122.4620, 47.2800], [-122.4620, 47.2740]]
    area.write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    assert main(["survey", str(area), str(cell), "--line-spacing-m", "40", "--from", "47.28,-122.45",
                 "--min-turn-radius-m", "2", "-o", str(tmp_path / "s")]) == 0
    plan = tmp_path / "s" / "ruston.plan"
    capsys.readouterr()
    def turns_of(report: dict) -> list[dict]:  # type: ignore[type-arg]
        return [f for f in report["alarms"] + report["warnings"] if f["attributes"].get("as_sailed")]

    code = main(["check", str(plan), str(cell), "--json"])
    sailed = json.loads(capsys.readouterr().out)
    turns = turns_of(sailed)
    assert len(turns) >= 5 and all(a["rule"].startswith(f"the turn at WP{a['leg']} as sailed (turn radius 20 m")
                                   for a in turns)
    crossing = [a for a in sailed["alarms"] if a["attributes"].get("as_sailed")]
    assert (code == 4) == bool(sailed["alarms"])
    assert all(a["distance_m"] == 0 for a in crossing)  # a turn that crosses a danger is an alarm
    assert all(f["distance_m"] > 0 for f in sailed["warnings"] if f["attributes"].get("as_sailed"))  # the margin warns
    assert main(["check", str(plan), str(cell), "--json", "--polyline-only"]) in (0, 4)
    plain = json.loads(capsys.readouterr().out)
    assert not turns_of(plain) and len(plain["alarms"]) + len(plain["warnings"]) < len(sailed["alarms"]) + len(sailed["warnings"])
    assert main(["check", str(plan), str(cell), "--json", "--min-turn-radius-m", "2"]) in (0, 4)
    nimble = json.loads(capsys.readouterr().out)  # a boat that turns in 2 m keeps to the polyline's water
    assert len(turns_of(nimble)) < len(turns)
    # the turns of the open-water part of the same survey are clean: every finding lies near the shore (south)
    assert all(a["lat"] < 47.2768 for a in turns)
