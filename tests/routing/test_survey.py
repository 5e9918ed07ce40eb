"""Survey areas on real charts: lines only in navigable water, covering it, not much longer than area / spacing."""

from __future__ import annotations

import functools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from tests.conftest import shared_cell
from usvmission.charts.reader import read_chart
from usvmission.cli.main import main
from usvmission.grid.model import build_model, points_box
from usvmission.routing.sailed import SailParams, sailed_path
from usvmission.routing.survey import (
    SurveyError,
    SurveyParams,
    lay_lines,
    places_sailed_out,
    plan_survey,
    sails_in,
)
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile

VESSEL = VesselProfile(draft_m=2.0, under_keel_m=0.5, hazard_clearance_m=20.0)
OPTS = ["--draft-m", "2", "--hazard-clearance-m", "20"]
# Annapolis: the mouth of the Severn, a shoal and a point of land inside the area (about 2.9 km2, half navigable)
ANNAPOLIS = [(38.930, -76.455), (38.930, -76.435), (38.945, -76.435), (38.945, -76.455), (38.930, -76.455)]


@functools.lru_cache(maxsize=1)
def _annapolis():  # type: ignore[no-untyped-def]
    chart = read_chart([shared_cell("US5MD1MC.000"), shared_cell("US4MD81M.000")])
    return chart, build_model(chart, VESSEL, parse_hex_side("50 m"), (-76.47, 38.92, -76.42, 38.955))


def test_lines_cover_the_navigable_water_and_stay_in_it() -> None:
    _, model = _annapolis()
    survey = plan_survey(model, "annapolis", ANNAPOLIS, SurveyParams(20.0))  # its time: bench/bench_survey.py
    assert survey.coverage >= 0.99
    assert 0 < survey.navigable_m2 < survey.area_m2  # the shoal and the land inside are not navigable
    bound = 1.10 * survey.navigable_m2 / 20.0
    assert survey.line_length_m <= bound, (survey.line_length_m, bound)
    exact = model.exact
    for a, b in survey.lines:
        assert exact.leg_ok(a, b)  # every line keeps the clearance by the chart's polygons
    for a, b in zip(survey.path_xy[:-1], survey.path_xy[1:]):
        assert exact.leg_ok(a, b) or model.env.navigable[model.grid.cell_of(*(a + b) / 2)]


@pytest.mark.parametrize("heading", [0.0, 45.0, 90.0, 135.0])
def test_lines_run_along_the_heading_a_spacing_apart(heading: float) -> None:
    region = shapely.Polygon([(0, 0), (1000, 0), (1000, 600), (0, 600)]).difference(shapely.Point(500, 300).buffer(120))
    lines = lay_lines(region, 25.0, heading)
    for a, b in lines:
        d = b - a
        course = np.degrees(np.arctan2(d[0], d[1])) % 180.0  # degrees true of the line (x east, y north)
        assert min(abs(course - heading), 180 - abs(course - heading)) < 1e-6
        assert shapely.covers(shapely.buffer(region, 1e-6), shapely.LineString([a, b]))
    covered = shapely.union_all([shapely.buffer(shapely.LineString(ln), 12.5) for ln in lines])
    assert shapely.area(shapely.intersection(covered, region)) / shapely.area(region) > 0.99


def test_the_auto_heading_needs_no_more_lines_than_the_sides_of_a_long_box() -> None:
    _, model = _annapolis()
    auto = plan_survey(model, "auto", ANNAPOLIS, SurveyParams(25.0))
    for heading in (0.0, 90.0):
        fixed = plan_survey(model, "fixed", ANNAPOLIS, SurveyParams(25.0, heading))
        assert len(auto.lines) <= len(fixed.lines)


@pytest.mark.parametrize(("polygon", "why"), [
    ([(38.93, -76.455), (38.93, -76.435), (38.93, -76.455)], "at least 3 distinct points"),
    ([(38.93, -76.455), (38.945, -76.435), (38.93, -76.435), (38.945, -76.455), (38.93, -76.455)],
     r"not a simple area \(self-intersection at 38\.9\d+, -76\.4\d+\)"),
    ([(38.9405, -76.4530), (38.9405, -76.4520), (38.9412, -76.4520), (38.9412, -76.4530), (38.9405, -76.4530)],
     "no water inside the polygon is navigable"),
    ([(10.0, 10.0), (10.0, 10.1), (10.1, 10.1), (10.1, 10.0), (10.0, 10.0)], "outside the charts"),
])
def test_bad_areas_are_refused_naming_the_survey_and_the_cause(polygon: list[tuple[float, float]], why: str) -> None:
    _, model = _annapolis()
    with pytest.raises(SurveyError, match=f"survey 'bad'.*{why}"):
        plan_survey(model, "bad", polygon, SurveyParams(20.0))


def test_corners_as_qgroundcontrol_lists_them_are_closed() -> None:
    """Issue 32: a polygon whose last point does not repeat the first is the same area, not an error."""
    _, model = _annapolis()
    open_ring = plan_survey(model, "open", ANNAPOLIS[:-1], SurveyParams(40.0))
    closed_ring = plan_survey(model, "closed", ANNAPOLIS, SurveyParams(40.0))
    assert open_ring.area_m2 == pytest.approx(closed_ring.area_m2) and len(open_ring.lines) == len(closed_ring.lines)


def test_holes_and_every_part_of_an_area_file_are_honoured(tmp_path: Path) -> None:
    """A GeoJSON hole is not surveyed and a MultiPolygon's second part is; a KML inner ring too; GPX routes apart."""
    from usvmission.mission.formats.area import read_area

    _, model = _annapolis()
    lat0, lat1 = min(p[0] for p in ANNAPOLIS), max(p[0] for p in ANNAPOLIS)
    lon0, lon1 = min(p[1] for p in ANNAPOLIS), max(p[1] for p in ANNAPOLIS)
    mid_lat, mid_lon = (lat0 + lat1) / 2, (lon0 + lon1) / 2
    dl, dn = (lat1 - lat0) / 6, (lon1 - lon0) / 6
    hole = [(mid_lat - dl, mid_lon - dn), (mid_lat - dl, mid_lon + dn), (mid_lat + dl, mid_lon + dn),
            (mid_lat + dl, mid_lon - dn), (mid_lat - dl, mid_lon - dn)]
    outer = [[lon, lat] for lat, lon in ANNAPOLIS]
    whole = plan_survey(model, "whole", ANNAPOLIS, SurveyParams(40.0))
    path = tmp_path / "holed.geojson"
    path.write_text(json.dumps({"type": "Polygon", "coordinates": [outer, [[lon, lat] for lat, lon in hole]]}))
    holed = plan_survey(model, "holed", read_area(path, "holed"), SurveyParams(40.0))
    hole_xy = shapely.Polygon(np.column_stack(model.frame.to_xy([p[1] for p in hole], [p[0] for p in hole])))
    assert holed.area_m2 < whole.area_m2 - 0.9 * shapely.area(hole_xy)
    assert not any(shapely.intersects(shapely.buffer(hole_xy, -1.0), shapely.LineString(ln)) for ln in holed.lines)
    kml = tmp_path / "holed.kml"
    coords = lambda ring: " ".join(f"{lon},{lat},0" for lat, lon in ring)  # noqa: E731
    kml.write_text(f'<kml xmlns="http://www.opengis.net/kml/2.2"><Placemark><Polygon><outerBoundaryIs><LinearRing>'
                   f'<coordinates>{coords(ANNAPOLIS)}</coordinates></LinearRing></outerBoundaryIs><innerBoundaryIs>'
                   f'<LinearRing><coordinates>{coords(hole)}</coordinates></LinearRing></innerBoundaryIs></Polygon>'
                   '</Placemark></kml>')
    assert plan_survey(model, "kml", read_area(kml, "kml"), SurveyParams(40.0)).area_m2 == pytest.approx(holed.area_m2)
    half = [(lat0, lon0), (lat0, mid_lon), (lat1, mid_lon), (lat1, lon0), (lat0, lon0)]
    other = [(lat0, mid_lon + dn), (lat0, lon1), (lat1, lon1), (lat1, mid_lon + dn), (lat0, mid_lon + dn)]
    multi = tmp_path / "two.geojson"
    multi.write_text(json.dumps({"type": "MultiPolygon", "coordinates": [[[[b, a] for a, b in half]],
                                                                          [[[b, a] for a, b in other]]]}))
    two = plan_survey(model, "two", read_area(multi, "two"), SurveyParams(40.0))
    first = plan_survey(model, "first", half, SurveyParams(40.0))
    assert two.area_m2 > 1.5 * first.area_m2 and len(two.lines) > len(first.lines)
    gpx = tmp_path / "two.gpx"
    rte = lambda ring: "<rte>" + "".join(f'<rtept lat="{a}" lon="{b}"/>' for a, b in ring[:-1]) + "</rte>"  # noqa: E731
    gpx.write_text(f'<gpx xmlns="http://www.topografix.com/GPX/1/1" version="1.1">{rte(half)}{rte(other)}</gpx>')
    parts = read_area(gpx, "two")
    assert len(parts) == 2 and all(rings[0][0] == rings[0][-1] for rings in parts)  # each route its own, closed
    assert plan_survey(model, "gpx", parts, SurveyParams(40.0)).area_m2 == pytest.approx(two.area_m2, rel=1e-6)


def _geojson(path: Path, ring: list[tuple[float, float]]) -> Path:
    path.write_text(json.dumps({"type": "Feature", "properties": {},
                                "geometry": {"type": "Polygon", "coordinates": [[[lon, lat] for lat, lon in ring]]}}))
    return path


def test_the_command_writes_a_mission_that_check_finds_clean(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    charts = [str(shared_cell("US5MD1MC.000")), str(shared_cell("US4MD81M.000"))]
    area = _geojson(tmp_path / "severn.geojson", ANNAPOLIS)
    out = tmp_path / "out"
    assert main(["survey", str(area), *charts, "--line-spacing-m", "30", *OPTS, "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    entry = report["survey"][0]
    # line ends are pulled back where the turn, sailed at the 20 m turn radius, would leave the water: 0.8 % of
    # the coverage here (99.7 % before the trims, 98.9 % after); turns that still leave it are said (below)
    assert entry["name"] == "severn" and entry["coverage"] >= 0.985 and entry["lines"] > 10
    assert entry["turns_trimmed"] > 0
    assert entry["duration_s"] > (entry["line_length_m"] + entry["transit_m"]) / VESSEL.cruise_speed_mps
    assert {p.name for p in out.iterdir()} >= {"severn.plan", "severn.waypoints", "severn.gpx", "severn.rtz",
                                              "severn.png", "severn.json"}
    assert main(["check", str(out / "severn.plan"), *charts, *OPTS, "--json", "--polyline-only"]) == 0
    assert json.loads(capsys.readouterr().out)["alarms"] == []  # every line and transit keeps the water
    sailed = main(["check", str(out / "severn.plan"), *charts, *OPTS, "--json"])
    turns = [a for a in json.loads(capsys.readouterr().out)["alarms"] if a["attributes"].get("as_sailed")]
    # where the turns as sailed still leave the water (the routed joins round the shoals), the survey said so
    assert (sailed == 4) == bool(turns) and (not turns or entry["turns_leaving_the_water"] > 0)


def test_a_small_item_limit_splits_the_survey_into_missions_that_join(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from usvmission.mission.files import read_mission_file

    charts = [str(shared_cell("US5MD1MC.000")), str(shared_cell("US4MD81M.000"))]
    area = _geojson(tmp_path / "severn.geojson", ANNAPOLIS)
    out = tmp_path / "out"
    assert main(["survey", str(area), *charts, "--line-spacing-m", "40", *OPTS, "--item-limit", "40", "-o", str(out)]) == 0
    err = capsys.readouterr().err
    parts = sorted(out.glob("severn-*.plan"))
    assert len(parts) >= 2 and "missions, each starting where the last ended" in err
    missions = [read_mission_file(str(p)) for p in parts]
    assert all(len(m.items) <= 40 for m in missions)
    for a, b in zip(missions[:-1], missions[1:]):
        last = a.waypoints()[-1]
        assert (round(b.home_lat_deg, 6), round(b.home_lon_deg, 6)) == (round(last.lat_deg, 6), round(last.lon_deg, 6))


@pytest.mark.parametrize(("text", "why"), [("{}", "holds no polygon"), ("not json", "not a readable")])
def test_an_area_file_without_a_polygon_is_one_line_and_writes_nothing(capsys, tmp_path: Path, text: str,  # type: ignore[no-untyped-def]
                                                                        why: str) -> None:
    area = tmp_path / "empty.geojson"
    area.write_text(text)
    out = tmp_path / "out"
    assert main(["survey", str(area), str(shared_cell("US5MD1MC.000")), "--line-spacing-m", "20", "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("error: InputError: survey 'empty'") and why in err[-1]
    assert not out.exists()


def test_a_spacing_of_zero_is_refused(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    area = _geojson(tmp_path / "a.geojson", ANNAPOLIS)
    assert main(["survey", str(area), str(shared_cell("US5MD1MC.000")), "--line-spacing-m", "0"]) == 1
    assert "--line-spacing-m must be > 0" in capsys.readouterr().err


def test_the_sensor_is_switched_on_along_each_line_only(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.mavenums import MavCmd

    charts = [str(shared_cell("US5MD1MC.000")), str(shared_cell("US4MD81M.000"))]
    area = _geojson(tmp_path / "severn.geojson", ANNAPOLIS)
    for limit, out in ((655, tmp_path / "one"), (30, tmp_path / "split")):
        assert main(["survey", str(area), *charts, "--line-spacing-m", "40", *OPTS, "--line-start", "DO_SET_RELAY,0,1",
                     "--line-end", "DO_SET_RELAY,0,0", "--item-limit", str(limit), "-o", str(out), "--json"]) == 0
        entry = json.loads(capsys.readouterr().out)["survey"][0]
        lines = entry["lines"]
        states = []
        on_m = 0.0
        for plan in sorted(out.glob("*.plan")):
            mission = read_mission_file(str(plan))
            relay_on = False
            last = (mission.home_lat_deg, mission.home_lon_deg)
            for it in mission.items[1:]:
                if it.command == MavCmd.DO_SET_RELAY:
                    assert it.param1 == 0
                    relay_on = it.param2 == 1
                    states.append(relay_on)
                elif it.command == MavCmd.NAV_WAYPOINT:
                    if relay_on:  # a leg sailed with the sensor on is part of a line: straight, within the area
                        on_m += float(np.hypot(it.lat_deg - last[0], (it.lon_deg - last[1]) * np.cos(np.radians(last[0]))))
                    last = (it.lat_deg, it.lon_deg)
            assert not relay_on  # each mission ends with the sensor off
        assert states[0] is True and states.count(False) >= lines
        assert all(a != b for a, b in zip(states[:-1], states[1:])) or limit < 655  # on, off, on, off ... in one mission
        assert abs(on_m * 111_320 - entry["line_length_m"]) < 0.02 * entry["line_length_m"]  # on exactly along lines


def test_swath_width_is_twice_depth_times_the_half_angle_tangent() -> None:
    from usvmission.routing.swath import swath_m

    assert swath_m(10.0, 90.0) == pytest.approx(20.0)
    assert swath_m(4.0, 120.0) == pytest.approx(8.0 * np.sqrt(3.0))


@pytest.mark.parametrize("cell", ["US5AK3MM.000", "US5OH10M.000"])
def test_depth_adaptive_lines_cover_the_seafloor_at_its_charted_depth(cell: str) -> None:
    """Burnett Inlet (depths to 180 m) and Put-in-Bay (2-9 m): seafloor coverage by the swath at the charted depth."""
    ring = {"US5AK3MM.000": [(56.060, -132.485), (56.060, -132.460), (56.075, -132.460), (56.075, -132.485)],
            "US5OH10M.000": [(41.648, -82.830), (41.648, -82.805), (41.662, -82.805), (41.662, -82.830)]}[cell]
    ring = [*ring, ring[0]]
    from usvmission.grid.model import points_box

    chart = read_chart(shared_cell(cell))
    model = build_model(chart, VESSEL, parse_hex_side("50 m"), points_box(ring, 620.0))
    survey = plan_survey(model, "swath", ring, SurveyParams(swath_angle_deg=120.0, overlap=0.1))
    assert survey.seafloor_coverage is not None and survey.fixed_seafloor_coverage is not None
    assert survey.seafloor_coverage >= 0.97
    assert survey.seafloor_coverage >= survey.fixed_seafloor_coverage - 1e-9  # never worse than one fixed spacing
    exact = model.exact
    assert all(exact.leg_ok(a, b) for a, b in survey.lines)


def test_racetrack_orders_every_line_once_with_the_skip() -> None:
    from usvmission.routing.survey import racetrack

    for rows in range(3, 40):
        for skip in (2, 3, 5):
            order = racetrack(rows, skip)
            assert sorted(order) == list(range(rows))
            full = rows - rows % (2 * skip)  # whole blocks: every step is skip rows, or back to the next block
            steps = [abs(b - a) for a, b in zip(order[: full], order[1: full])]
            assert all(step in (skip - 1, skip, skip + 1) for step in steps), (rows, skip, order)


def test_lines_closer_than_twice_the_turn_radius_are_sailed_as_a_racetrack() -> None:
    """At 15 m spacing and a 20 m turn radius no two consecutive lines lie nearer than the turn can reach."""
    from tests.conftest import DEMO_CHART
    from usvmission.grid.model import points_box

    chart = read_chart(DEMO_CHART)
    ring = [(21.8265, 112.6635), (21.8265, 112.6670), (21.8295, 112.6670), (21.8295, 112.6635), (21.8265, 112.6635)]
    vessel = VesselProfile(min_turn_radius_m=20.0)
    model = build_model(chart, vessel, parse_hex_side("50 m"), points_box(ring, 600.0))
    survey = plan_survey(model, "tight", ring, SurveyParams(15.0, 90.0))
    mids = np.array([(a + b) / 2 for a, b in survey.lines])
    gaps = np.abs(np.diff(mids[:, 1]))  # east-west lines: the gap between consecutive lines is north-south
    whole = len(survey.lines) - len(survey.lines) % 8  # blocks of 2 x 4 rows (skip = ceil(40 / 15) + 1)
    assert len(survey.lines) >= 16
    assert (gaps[: whole - 1] >= 2 * 20.0 - 1e-6).all()  # every turn at least the turn's diameter wide
    assert survey.coverage >= 0.99


def test_each_line_is_run_into_along_its_own_direction_where_the_water_allows() -> None:
    _, model = _annapolis()
    survey = plan_survey(model, "lead", ANNAPOLIS, SurveyParams(40.0, lead_in_m=30.0))
    path = survey.path_xy
    led = 0
    for (s_idx, e_idx), (a, b) in zip(survey.line_points, survey.lines):
        assert np.allclose(path[s_idx], a) and np.allclose(path[e_idx], b)
        if s_idx == 0:
            continue
        before = path[s_idx - 1]
        along = (a - before) / np.hypot(*(a - before))
        if np.isclose(np.hypot(*(a - before)), 30.0) and np.allclose(along, (b - a) / np.hypot(*(b - a))):
            led += 1
            assert model.exact.leg_ok(before, a)
    assert led >= len(survey.lines) // 2  # most lines have room for the run-in
    plain = plan_survey(model, "plain", ANNAPOLIS, SurveyParams(40.0))
    # the run-in is sailed on top of the lines; the turn into a run-in can need a line end pulled back (a turn radius
    # at most, here and there), never a line given up
    assert survey.transit_m > plain.transit_m and len(survey.lines) == len(plain.lines)
    assert survey.line_length_m == pytest.approx(plain.line_length_m, rel=0.01)


@pytest.mark.parametrize("lead_m", [0.0, 30.0])
def test_a_survey_entered_at_its_first_line_keeps_its_order_and_drops_only_the_way_there(lead_m: float) -> None:
    _, model = _annapolis()
    start = (38.9300, -76.4300)  # east of the area, in the bay
    laid = plan_survey(model, "entry", ANNAPOLIS, SurveyParams(40.0, lead_in_m=lead_m), start)
    entered = laid.from_entry()
    k = laid.entry_index
    assert k > 0 and laid.entry_transit_m > 0  # the way from the start to the first line was laid
    first_start = laid.path_xy[laid.line_points[0][0]]
    assert np.allclose(entered.path_xy[0], laid.path_xy[k])
    # the entry is the first line's start, or its run-in just before it
    assert laid.line_points[0][0] - k == (1 if lead_m and not np.allclose(entered.path_xy[0], first_start) else 0)
    for (s0, e0), (s1, e1) in zip(laid.line_points, entered.line_points):
        assert np.allclose(laid.path_xy[s0], entered.path_xy[s1]) and np.allclose(laid.path_xy[e0], entered.path_xy[e1])
    way = float(np.hypot(*np.diff(laid.path_xy[:k + 1], axis=0).T).sum())
    assert entered.transit_m == pytest.approx(laid.transit_m - way)
    assert entered.duration_s == pytest.approx(laid.duration_s - way / model.vessel.cruise_speed_mps)
    assert entered.lines is laid.lines and np.array_equal(entered.from_entry().path_xy, entered.path_xy)
    assert plan_survey(model, "no start", ANNAPOLIS, SurveyParams(40.0)).entry_index == 0


def test_a_start_on_land_and_a_tiny_item_limit_are_one_line_errors(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    charts = [str(shared_cell("US5MD1MC.000")), str(shared_cell("US4MD81M.000"))]
    area = _geojson(tmp_path / "severn.geojson", ANNAPOLIS)
    out = tmp_path / "out"
    assert main(["survey", str(area), *charts, "--line-spacing-m", "40", *OPTS, "--from", "38.9405,-76.4525",
                 "-o", str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("error: BlockedPointError: start (38.940500, -76.452500) is not navigable")
    assert main(["survey", str(area), *charts, "--line-spacing-m", "40", "--item-limit", "3", "-o", str(out)]) == 1
    assert "--item-limit must be at least 5" in capsys.readouterr().err
    assert not out.exists()


def _one_depth_share(model, lines) -> float:  # type: ignore[no-untyped-def]
    from usvmission.routing.swath import depth_field, one_depth_share

    return one_depth_share(lines, depth_field(model))


def test_contour_lines_keep_to_one_charted_depth_and_cover_the_water(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    _, model = _annapolis()
    contour = plan_survey(model, "contour", ANNAPOLIS, SurveyParams(30.0, "contour"))
    parallel = plan_survey(model, "parallel", ANNAPOLIS, SurveyParams(30.0))
    assert contour.as_dict()["heading_deg"] == "contour" and contour.coverage >= 0.99
    # measured 0.98 against 0.61 for the parallel lines of the auto heading
    assert _one_depth_share(model, contour.lines) > 0.95 > 0.8 > _one_depth_share(model, parallel.lines)
    exact = model.exact
    assert all(exact.leg_ok(a, b) for ln in contour.lines for a, b in zip(ln[:-1], ln[1:]))
    for s_idx, e_idx in contour.line_points:  # each line is sailed whole between its marks
        line = contour.path_xy[s_idx:e_idx + 1]
        assert any(line.shape == ln.shape and np.allclose(line, ln) for ln in contour.lines)
    r = model.vessel.min_turn_radius_m  # no ring a boat turning at its radius cannot sail round
    rings = [ln for ln in contour.lines if np.allclose(ln[0], ln[-1])]
    assert all(shapely.area(shapely.Polygon(ln)) >= math.pi * r ** 2 for ln in rings)
    charts = [str(shared_cell("US5MD1MC.000")), str(shared_cell("US4MD81M.000"))]
    area = _geojson(tmp_path / "severn.geojson", ANNAPOLIS)
    out = tmp_path / "out"
    assert main(["survey", str(area), *charts, "--line-spacing-m", "40", "--heading-deg", "contour", *OPTS,
                 "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["survey"][0]["heading_deg"] == "contour"
    for plan in sorted(out.glob("*.plan")):  # the lines and transits keep the water; the turns between rings are
        # not yet fitted to the turn radius (issue 32), so the legs alone are judged here
        assert main(["check", str(plan), *charts, *OPTS, "--json", "--polyline-only"]) == 0
        assert json.loads(capsys.readouterr().out)["alarms"] == []


def _flat_model(depare: bool):  # type: ignore[no-untyped-def]
    """A made-up chart 2 x 2 km near (0, 0): one depth area of 10 m (or none) and an island."""
    from usvmission.charts.chart import Chart

    sea = shapely.box(0.0, 0.0, 0.02, 0.02)
    layers = {"M_COVR": [(sea, {"CATCOV": 1})], "LNDARE": [(shapely.Point(0.01, 0.01).buffer(0.002), {})]}
    if depare:
        layers["DEPARE"] = [(sea, {"DRVAL1": 10.0})]
    chart = Chart.from_geometries(layers)  # type: ignore[arg-type]
    return build_model(chart, VESSEL, parse_hex_side("50 m"), (0.0, 0.0, 0.02, 0.02))


FLAT = [(0.002, 0.002), (0.002, 0.018), (0.018, 0.018), (0.018, 0.002), (0.002, 0.002)]


def test_contour_lines_where_no_contour_is_charted_are_refused_naming_why() -> None:
    with pytest.raises(SurveyError, match="survey 'flat'.*needs a depth contour inside the area"):
        plan_survey(_flat_model(True), "flat", FLAT, SurveyParams(30.0, "contour"))
    assert plan_survey(_flat_model(True), "flat", FLAT, SurveyParams(30.0)).coverage >= 0.99  # parallel lines work


def test_a_swath_where_the_chart_has_no_depth_is_refused_naming_why() -> None:
    with pytest.raises(SurveyError, match="survey 'flat'.*swath_angle_deg needs charted depths"):
        plan_survey(_flat_model(False), "flat", FLAT, SurveyParams(0.0, None, 120.0))
    with pytest.raises(SurveyError, match="survey 'flat'.*no water inside the polygon is navigable"):
        plan_survey(_flat_model(False), "flat", FLAT, SurveyParams(30.0))


def test_what_is_not_covered_is_told_by_cause_and_adds_up_to_the_area() -> None:
    from usvmission.routing.survey import UNCOVERED_CAUSES

    _, model = _annapolis()
    survey = plan_survey(model, "annapolis", ANNAPOLIS, SurveyParams(20.0))
    parts = dict(survey.uncovered_parts)
    assert set(parts) <= set(UNCOVERED_CAUSES)
    assert shapely.area(parts["land"]) > 1e5 and shapely.area(parts["too shallow or no depth charted"]) > 1e4
    assert shapely.area(parts["within the hazard clearance"]) > 0
    covered = survey.navigable_m2 - survey.uncovered_m2
    total = covered + sum(shapely.area(g) for g in parts.values())
    assert total == pytest.approx(survey.area_m2, rel=0.005)
    assert shapely.area(parts.get("navigable, not reached", shapely.Polygon())) == pytest.approx(survey.uncovered_m2, rel=0.01)
    land = model.area.land
    assert shapely.area(shapely.difference(parts["land"], land)) < 1.0  # the land part is charted land
    report = survey.as_dict()["uncovered_by_cause_m2"]
    assert report["land"] == pytest.approx(shapely.area(parts["land"]), abs=0.1)


def test_an_area_half_outside_the_charts_is_said_and_both_coverages_are_reported(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Issue 32: 47 % outside the charts reported "coverage 100.0 %" and nothing else."""
    from tests.conftest import DEMO_CHART

    ring = [[112.97, 21.60], [113.03, 21.60], [113.03, 21.62], [112.97, 21.62], [112.97, 21.60]]
    area = tmp_path / "edge.geojson"
    area.write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    assert main(["survey", str(area), str(DEMO_CHART), "--line-spacing-m", "100", "-o", str(tmp_path / "o")]) == 0
    out = capsys.readouterr()
    assert "warning: 50% of the area" in out.err and "lies outside the charts read" in out.err
    report = json.loads((tmp_path / "o" / "edge.json").read_text())
    entry = report["survey"][0]
    assert entry["coverage"] > entry["coverage_to_contour"] > 0.9  # to the safety contour, the clearance band is not
    assert "to the safety contour" in out.out and report["check"]["safe"] in (True, False)


def test_a_run_out_follows_each_line_and_each_line_reports_its_depths(demo_model_m) -> None:  # type: ignore[no-untyped-def]
    """Issue 32, part 5: `run_out_m` past each line end along it (the sensor marks stay on the line), and per line its
    length, charted depth range and, with a swath angle, the swath at those depths."""
    ring = [(21.8265, 112.6635), (21.8265, 112.6670), (21.8295, 112.6670), (21.8295, 112.6635), (21.8265, 112.6635)]
    plain = plan_survey(demo_model_m, "plain", ring, SurveyParams(60.0))
    ran = plan_survey(demo_model_m, "ran", ring, SurveyParams(60.0, run_out_m=30.0))
    assert len(ran.lines) == len(plain.lines) and len(ran.path_xy) >= len(plain.path_xy) + len(ran.lines) - 1
    for (start, end), line in zip(ran.line_points, ran.lines):
        assert np.allclose(ran.path_xy[end], line[-1]) and np.allclose(ran.path_xy[start], line[0])
        if end + 1 < len(ran.path_xy):  # the run-out: 30 m on along the line's own direction
            ahead = ran.path_xy[end + 1] - line[-1]
            along = (line[-1] - line[-2]) / np.hypot(*(line[-1] - line[-2]))
            assert np.hypot(*ahead) == pytest.approx(30.0, abs=1e-6) and float(ahead @ along) == pytest.approx(30.0)
    entries = ran.as_dict()["per_line"]
    assert len(entries) == len(ran.lines) and all(e["depth_m"] is not None for e in entries)  # type: ignore[index, union-attr]
    swath = plan_survey(demo_model_m, "swath", ring, SurveyParams(swath_angle_deg=120.0)).as_dict()["per_line"]
    lo, hi = swath[0]["depth_m"]  # type: ignore[index]
    assert swath[0]["swath_m"][0] == pytest.approx(2 * lo * math.tan(math.radians(60)), abs=0.1)  # type: ignore[index]
    with pytest.raises(ValueError, match="run_out_m"):
        SurveyParams(60.0, run_out_m=-1.0)


def test_cross_lines_are_square_sailed_after_the_main_lines_and_reported_apart(demo_model_m) -> None:  # type: ignore[no-untyped-def]
    ring = [(21.8265, 112.6635), (21.8265, 112.6670), (21.8295, 112.6670), (21.8295, 112.6635), (21.8265, 112.6635)]
    plain = plan_survey(demo_model_m, "plain", ring, SurveyParams(60.0, 90.0))
    tied = plan_survey(demo_model_m, "tied", ring, SurveyParams(60.0, 90.0, cross_spacing_m=150.0))
    assert len(tied.lines) == len(plain.lines) and tied.coverage == pytest.approx(plain.coverage)
    assert tied.cross_lines and tied.as_dict()["cross_lines"] == len(tied.cross_lines)
    for ln in tied.cross_lines:  # square to the main lines (east-west): north-south
        d = ln[-1] - ln[0]
        assert abs(d[0]) < 1e-6 * abs(d[1])
    assert tied.cross_line_m == pytest.approx(sum(float(np.hypot(*np.diff(c, axis=0).T).sum()) for c in tied.cross_lines))
    last_main = max(e for s, e in tied.line_points[:len(tied.lines)])
    assert all(s > last_main for s, _ in tied.line_points[len(tied.lines):])  # after every main line
    assert tied.duration_s > plain.duration_s


# Issue 32's own case: off Ruston on US5WA22M at 40 m, a U-turn two turn radii wide; before the turns were planned the
# simulated boat left safe water at 10 line ends while `check` of the polyline found nothing
RUSTON = [(47.2740, -122.4620), (47.2740, -122.4520), (47.2800, -122.4520), (47.2800, -122.4620), (47.2740, -122.4620)]


def test_turns_are_planned_at_the_turn_radius_so_check_finds_the_survey_clean_as_sailed(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    chart = str(shared_cell("US5WA22M.000"))
    area = _geojson(tmp_path / "ruston.geojson", RUSTON)
    out = tmp_path / "o"
    assert main(["survey", str(area), chart, "--line-spacing-m", "40", "--from", "47.28,-122.45", "-o", str(out),
                 "--json"]) == 0
    entry = json.loads(capsys.readouterr().out)["survey"][0]
    assert entry["turns_planned"] >= entry["lines"] // 2 and entry["turns_leaving_the_water"] == 0
    assert entry["coverage"] >= 0.985
    assert main(["check", str(out / "ruston.plan"), chart, "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["alarms"] == []
    assert [w for w in report["warnings"] if w["attributes"].get("as_sailed")] == []  # no turn even nears a danger


def test_a_perimeter_ring_keeps_a_turn_radius_inside_the_water_and_adds_to_the_coverage(demo_model_m) -> None:  # type: ignore[no-untyped-def]
    from usvmission.routing.survey import area_polygon, perimeter_rings

    model = demo_model_m
    area = [(21.8265, 112.6635), (21.8265, 112.6670), (21.8295, 112.6670), (21.8295, 112.6635), (21.8265, 112.6635)]
    plain = plan_survey(model, "plain", area, SurveyParams(60.0))
    rim = plan_survey(model, "rim", area, SurveyParams(60.0, perimeter=True))
    assert rim.perimeter_lines and rim.perimeter_m > 0 and rim.coverage > plain.coverage
    first, last = rim.line_points[0]
    assert np.allclose(rim.path_xy[first], rim.path_xy[last]) and last - first > 4  # the ring is sailed first
    region = shapely.intersection(area_polygon(model, "rim", area), model.area.water)
    r = model.vessel.min_turn_radius_m
    for ring in perimeter_rings(region, r, 60.0):
        assert np.allclose(ring[0], ring[-1])
        inside = shapely.distance(shapely.boundary(region), shapely.points(ring))
        assert 29.5 <= inside.min() <= 30.5  # half a spacing in (less the half metre it is simplified by): its
        # swath reaches the edge of the water


@pytest.mark.parametrize(("spacing_m", "count"), [(60.0, 1), (40.0, 1), (20.0, 2), (10.0, 4)])
def test_perimeter_rings_cover_the_band_a_turn_reaches_past_the_line_ends(spacing_m: float, count: int) -> None:
    """Rings half a spacing in, then a spacing apart, as many as cover two turn radii (20 m) from the edge: in a
    square of open water, ``count`` concentric rings at those insets, each rounding the corners at the turn
    radius."""
    from usvmission.routing.survey import perimeter_count, perimeter_rings

    assert perimeter_count(20.0, spacing_m) == count
    square = shapely.box(0.0, 0.0, 600.0, 600.0)
    rings = perimeter_rings(square, 20.0, spacing_m)
    assert len(rings) == count
    for k, ring in enumerate(rings):
        inset = spacing_m / 2 + k * spacing_m
        gap = shapely.distance(shapely.boundary(square), shapely.points(ring))
        assert inset - 0.5 <= gap.min() <= inset + 0.01
        # the corner: a quarter circle of the turn radius whose centre is inset + radius in from both sides
        corner = ring[np.argmin(np.hypot(*ring.T))]
        assert np.hypot(*(corner - (inset + 20.0))) == pytest.approx(20.0, abs=0.6)
    covered = shapely.union_all(shapely.buffer([shapely.LineString(r) for r in rings], spacing_m / 2))
    band = shapely.difference(square, shapely.buffer(square, -40.0))
    left = shapely.difference(band, covered)
    c = count * spacing_m + 20.0  # the corners, rounded at the turn radius, are all that is left
    corners = shapely.union_all([shapely.box(x, y, x + c, y + c) for x in (0.0, 600.0 - c) for y in (0.0, 600.0 - c)])
    assert shapely.area(shapely.difference(left, corners)) < 1.0
    assert shapely.area(left) < 0.03 * shapely.area(band)


def test_contour_rings_a_boat_cannot_sail_round_are_left_out() -> None:
    """Issue 32: contour mode laid closed rings down to 0.2 m radius. A made-up chart: 10 m water with two 5 m shoals,
    one 12 m across (its isobath a ring inside the 20 m turn circle), one 400 m across."""
    from usvmission.charts.chart import Chart
    from usvmission.routing.survey import area_polygon, lay_contour
    from usvmission.routing.swath import depth_field

    sea = shapely.box(0.0, 0.0, 0.02, 0.02)
    small, large = shapely.Point(0.005, 0.005).buffer(0.00006), shapely.Point(0.013, 0.013).buffer(0.0018)
    chart = Chart.from_geometries({  # type: ignore[arg-type]
        "M_COVR": [(sea, {"CATCOV": 1})],
        "DEPARE": [(sea.difference(small).difference(large), {"DRVAL1": 10.0}), (small, {"DRVAL1": 5.0}),
                   (large, {"DRVAL1": 5.0})]})
    model = build_model(chart, VESSEL, parse_hex_side("50 m"), (0.0, 0.0, 0.02, 0.02))
    r = VESSEL.min_turn_radius_m
    region = shapely.intersection(area_polygon(model, "s", FLAT), model.area.water)

    def tight(lines: list[np.ndarray]) -> list[np.ndarray]:
        return [ln for ln in lines if np.allclose(ln[0], ln[-1]) and shapely.area(shapely.Polygon(ln)) < math.pi * r ** 2]

    assert tight(lay_contour(region, depth_field(model), 30.0, "s"))  # laid for a boat that turns on the spot
    survey = plan_survey(model, "s", FLAT, SurveyParams(30.0, "contour"))
    assert not tight(list(survey.lines)) and survey.coverage > 0.97
    assert all(shapely.length(shapely.LineString(ln)) >= r for ln in survey.lines if np.allclose(ln[0], ln[-1]))


def test_a_survey_reports_its_progress_piece_by_piece(demo_model_m) -> None:  # type: ignore[no-untyped-def]
    """Long surveys show progress (a 50 km2 area at 50 m spacing: 162 lines, 65 s, 482 MB peak, measured)."""
    ring = [(21.8265, 112.6635), (21.8265, 112.6670), (21.8295, 112.6670), (21.8295, 112.6635), (21.8265, 112.6635)]
    seen: list[tuple[int, int]] = []
    survey = plan_survey(demo_model_m, "p", ring, SurveyParams(60.0), progress=lambda k, n: seen.append((k, n)))
    assert seen and seen[0][0] == 0 and all(n == seen[0][1] for _, n in seen)
    assert [k for k, _ in seen] == sorted(k for k, _ in seen) and seen[-1][0] < seen[0][1]
    assert seen[0][1] >= len(survey.lines)


def test_the_places_a_path_sailed_whole_leaves_the_water_are_found_and_only_those() -> None:
    """Two U-turns between lines 30 m apart at a 20 m turn radius: the one laid against the water's edge swings
    out past it (one place, its legs), the one with room does not."""
    path = np.array([(0.0, 0.0), (0.0, 300.0), (30.0, 300.0), (30.0, 0.0), (60.0, 0.0), (60.0, 300.0)])
    sail = SailParams(2.0, 20.0, 10.0)
    water = shapely.box(-60.0, -100.0, 120.0, 310.0)  # 10 m beyond the north ends; 100 m beyond the south ones
    places = places_sailed_out(path, sail, water)
    assert len(places) == 1 and set(places[0]) <= {2, 3, 4}
    assert places_sailed_out(path, sail, shapely.box(-60.0, -100.0, 120.0, 400.0)) == []


def test_a_turn_straight_back_is_judged_both_ways_round() -> None:
    """Straight back along the same line the boat turns left or right on centimetres of where it is: the simulated
    boat happens to turn south here, so water only to the south fits the corner sailed once, yet it is judged
    clear only where either way round keeps to the water."""
    sail = SailParams(2.5, 20.0, 10.0)
    corner = np.array([(-150.0, 0.0), (0.0, 0.0), (-150.0, 0.0)])
    south_only = shapely.box(-200.0, -60.0, 40.0, 3.0)
    track, _ = sailed_path(corner, sail)
    assert shapely.contains_xy(south_only, *track.T).all()  # the way round it happens to take fits
    assert not sails_in(corner, sail, south_only)
    assert sails_in(corner, sail, shapely.box(-200.0, -60.0, 40.0, 60.0))
    assert sails_in(np.array([(-150.0, 0.0), (0.0, 0.0), (0.0, 150.0)]), sail, shapely.box(-200.0, -40.0, 40.0, 200.0))


@pytest.mark.parametrize(("cell", "ring"), [
    ("US5WA22M.000", [(47.262, -122.437), (47.262, -122.415), (47.280, -122.415), (47.280, -122.437)]),
    ("US5OH10M.000", [(41.648, -82.830), (41.648, -82.805), (41.662, -82.805), (41.662, -82.830)]),
], ids=["Tacoma waterways", "Put-in-Bay"])
@pytest.mark.parametrize("perimeter", [False, True], ids=["plain", "perimeter"])
def test_a_survey_sailed_whole_never_leaves_the_free_water(cell: str, ring: list[tuple[float, float]],
                                                          perimeter: bool) -> None:
    """
    Tacoma's waterways (narrow slips and pier corners, lines into corners narrower than a turn) and Put-in-Bay
    (islands, short lines) at 20 m, with and without the perimeter rings: the whole survey, sailed, never leaves
    the free water (land, shallows, dangers). Before the turns were judged with the way the boat came into them,
    and both ways round where they turn straight back, it left it at one and two places (33 m and 28 m); with
    rings half a spacing in, Put-in-Bay's left it at two (53 m: lines into a wedge too narrow to turn in, the way
    out of each found to ground only after the line laid from it was left out) before dead-end lines could be left
    out more than one at a time. The turns said to leave the water (within the clearance) are reported as such.
    """
    chart = read_chart([shared_cell(cell)])
    ring = [*ring, ring[0]]
    model = build_model(chart, VESSEL, parse_hex_side("50 m"), points_box(ring, 620.0))
    survey = plan_survey(model, "area", ring, SurveyParams(20.0, perimeter=perimeter))
    v = model.vessel
    sail = SailParams(v.cruise_speed_mps, v.min_turn_radius_m, v.arrived_radius_m)
    assert places_sailed_out(survey.path_xy, sail, model.exact.free) == []
    assert len(places_sailed_out(survey.path_xy, sail, model.area.water)) <= survey.unfit_turns
    entry = survey.as_dict()
    assert entry["dead_end_pieces_left_out"] == survey.dead_end_pieces
    assert entry["turns_leaving_the_water"] == survey.unfit_turns
