"""Exact geometry: points keep the clearance by the chart's polygons, and no hex side blocks water that connects."""

from __future__ import annotations

import functools

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import shared_cell
from usvmission.charts.navigable import NavigableArea, clear_buffer
from usvmission.charts.reader import read_chart
from usvmission.errors import BlockedPointError, NoPathError
from usvmission.geo import LocalFrame
from usvmission.grid.model import build_model
from usvmission.routing.check import check_route
from usvmission.routing.exact import ExactWater, corridor_path
from usvmission.routing.route import plan_route
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile

VESSEL = VesselProfile(draft_m=2.0, under_keel_m=0.5, hazard_clearance_m=20.0)
TACOMA = (-122.45, 47.24, -122.36, 47.30)  # Commencement Bay and its waterways, between piers


def _synthetic(walls: shapely.Geometry, clearance_m: float = 20.0) -> ExactWater:
    sea = shapely.box(0, 0, 1000, 1000)
    free = shapely.difference(sea, walls)
    area = NavigableArea(LocalFrame(0, 0, "tmerc"), clear_buffer(free, -clearance_m), walls, shapely.Polygon(), sea, sea,
                         free=free)
    return ExactWater(area, clearance_m, 5.0)


SERPENT = _synthetic(shapely.union(shapely.box(300, 0, 320, 800), shapely.box(600, 200, 620, 1000)))


@settings(max_examples=60, deadline=None)
@given(st.floats(25, 975), st.floats(25, 975), st.floats(25, 975), st.floats(25, 975))
def test_the_corridor_joins_any_two_points_of_connected_water(x1: float, y1: float, x2: float, y2: float) -> None:
    a, b = np.array([x1, y1]), np.array([x2, y2])
    if not (SERPENT.point_ok(a) and SERPENT.point_ok(b)):
        return
    path = corridor_path(SERPENT, a, b)
    assert path is not None
    assert np.allclose(path[0], a) and np.allclose(path[-1], b)
    assert all(SERPENT.leg_ok(p, q) for p, q in zip(path[:-1], path[1:]))
    # taut: no longer than the way round the walls' ends by their clearance circles, and never shorter than straight
    assert shapely.length(shapely.LineString(path)) >= float(np.hypot(*(b - a))) - 1e-6
    assert shapely.length(shapely.LineString(path)) <= float(np.hypot(*(b - a))) + 2 * 2000 + 1e-6


def test_a_passage_narrower_than_twice_the_clearance_is_named_with_its_width() -> None:
    walls = shapely.difference(shapely.box(490, 0, 510, 1000), shapely.box(480, 600, 520, 630))  # a 30 m gap
    water = _synthetic(walls)
    assert corridor_path(water, np.array([100.0, 500.0]), np.array([900.0, 500.0])) is None
    from usvmission.routing.exact import narrowest_passage

    narrow = narrowest_passage(water, np.array([100.0, 500.0]), np.array([900.0, 500.0]))
    assert narrow is not None and abs(narrow.width_m - 30.0) < 1.5 and 595 < narrow.y < 635


@functools.lru_cache(maxsize=1)
def _tacoma():  # type: ignore[no-untyped-def]
    chart = read_chart(shared_cell("US5WA22M.000"))
    return chart, build_model(chart, VESSEL, parse_hex_side("50 m"), TACOMA)  # the default hex side


def _points_near_boundaries(model, count: int, seed: int) -> list[tuple[float, float]]:  # type: ignore[no-untyped-def]
    """Points that keep the clearance by the chart but whose 50 m cell touches unnavigable area."""
    exact = model.exact
    rng = np.random.default_rng(seed)
    w, s, e, n = shapely.bounds(model.area.water)
    xy = np.column_stack([rng.uniform(w, e, 6000), rng.uniform(s, n, 6000)])
    rr, cc = model.grid.cell_of(xy[:, 0], xy[:, 1])
    on = model.grid.contains(rr, cc)
    xy, rr, cc = xy[on], rr[on], cc[on]
    keep = [p for p, r, c in zip(xy, rr, cc) if not model.env.navigable[r, c] and exact.point_ok(p)]
    lon, lat = model.frame.to_lonlat(*np.array(keep[:count]).T)
    return list(zip(lat.tolist(), lon.tolist()))


def test_points_beside_piers_and_in_narrow_waterways_are_planned_at_the_default_hex_side() -> None:
    chart, model = _tacoma()
    big = int(np.argmax(shapely.area(model.exact.parts)))
    points = [p for p in _points_near_boundaries(model, 60, 5)
              if model.exact.part_of(np.array(model.frame.to_xy(p[1], p[0]))) == big][:16]
    assert len(points) == 16
    corridors = 0
    for a, b in zip(points[::2], points[1::2]):
        route = plan_route(model, a, b)  # each point's own 50 m cell is unnavigable: the old planner refused it
        assert np.allclose(route.waypoints_latlon[0], a) and np.allclose(route.waypoints_latlon[-1], b)
        report = check_route(chart, VESSEL, route.waypoints_latlon, area=model.area)
        assert report.alarms == [], [f.line() for f in report.alarms]
        corridors += route.corridor
    assert corridors >= 1  # some of them only the exact corridor joins at this hex side


def test_a_point_inside_the_clearance_is_refused_with_what_blocks_it_and_how_far() -> None:
    _, model = _tacoma()
    exact = model.exact
    rng = np.random.default_rng(2)
    w, s, e, n = shapely.bounds(model.area.water)
    for x, y in np.column_stack([rng.uniform(w, e, 4000), rng.uniform(s, n, 4000)]):
        d = exact.point_clearance_m(np.array([x, y]))
        if 3.0 < d < 15.0:
            lon, lat = model.frame.to_lonlat(x, y)
            with pytest.raises(BlockedPointError, match=r"m (from|clearance)"):
                plan_route(model, (float(lat), float(lon)), (47.28, -122.43))
            return
    pytest.fail("no point inside the clearance band found")


def test_a_berth_inside_the_clearance_band_is_left_by_a_short_leg_with_the_berth_clearance() -> None:
    from dataclasses import replace

    chart, model = _tacoma()
    exact = model.exact
    rng = np.random.default_rng(4)
    w, s, e, n = shapely.bounds(model.area.water)
    berth = None
    for x, y in np.column_stack([rng.uniform(w, e, 6000), rng.uniform(s, n, 6000)]):
        d = exact.point_clearance_m(np.array([x, y]))
        if 8.0 < d < 14.0 and not exact.point_ok(np.array([x, y])):
            berth = (x, y, d)
            break
    assert berth is not None
    lon, lat = model.frame.to_lonlat(berth[0], berth[1])
    a, b = (float(lat), float(lon)), (47.28, -122.43)
    with pytest.raises(BlockedPointError):
        plan_route(model, a, b)
    alongside = replace(VESSEL, berth_clearance_m=5.0, berth_distance_m=100.0)
    moored = build_model(chart, alongside, parse_hex_side("50 m"), TACOMA)
    route = plan_route(moored, a, b)
    assert 0 < route.berth_m <= 100.0
    assert np.allclose(route.waypoints_latlon[0], a)
    strict = check_route(chart, VESSEL, route.waypoints_latlon, area=model.area)
    assert strict.alarms and all(f.leg == 1 for f in strict.alarms)  # only the berth leg comes inside 20 m
    lenient = check_route(chart, alongside, route.waypoints_latlon, area=moored.area)
    assert lenient.alarms == [], [f.line() for f in lenient.alarms]
    assert any("berth" in f.rule for f in lenient.warnings)


def test_water_the_clearance_separates_is_unreachable_naming_the_enclosed_point_and_the_passage() -> None:
    from usvmission.grid.costs import build_environment
    from usvmission.grid.hexgrid import HexGrid
    from usvmission.grid.model import Model

    # a small basin behind a wall with a 30 m gap: the water joins it to the sea, the 20 m clearance does not
    walls = shapely.union(shapely.difference(shapely.box(700, 0, 720, 1000), shapely.box(690, 600, 730, 630)),
                          shapely.box(700, 0, 1000, 20))
    water = _synthetic(walls)
    grid = HexGrid.covering((0, 0, 1000, 1000), 50.0, water.area.frame)
    model = Model(None, VESSEL, water.area, build_environment(water.area, grid))  # type: ignore[arg-type]
    lon, lat = water.area.frame.to_lonlat(np.array([100.0, 900.0]), np.array([500.0, 500.0]))
    with pytest.raises(NoPathError, match=r"goal \(.*\) is enclosed.*passage 3[01] m wide.*narrower than twice"):
        plan_route(model, (float(lat[0]), float(lon[0])), (float(lat[1]), float(lon[1])))


def test_route_and_check_on_the_command_line_with_a_berth_clearance(capsys, tmp_path) -> None:  # type: ignore[no-untyped-def]
    import json

    from tests.routing.test_check import qgc_waypoints
    from usvmission.cli.main import main

    chart, model = _tacoma()
    exact = model.exact
    rng = np.random.default_rng(6)
    w, s, e, n = shapely.bounds(model.area.water)
    found = next((x, y) for x, y in np.column_stack([rng.uniform(w, e, 8000), rng.uniform(s, n, 8000)])
                 if 8.0 < exact.point_clearance_m(np.array([x, y])) < 14.0)
    lon, lat = model.frame.to_lonlat(*found)
    opts = ["--draft-m", "2", "--hazard-clearance-m", "20"]
    berth = ["--berth-clearance-m", "5", "--berth-distance-m", "100"]
    cell = str(shared_cell("US5WA22M.000"))
    args = ["route", cell, "--from", f"{lat:.8f},{lon:.8f}", "--to", "47.28,-122.43", *opts]
    assert main([*args, "--json"]) == 1
    err = capsys.readouterr().err
    assert "is not navigable" in err and "--berth-clearance-m M" in err  # the refusal names the way out
    assert main([*args, *berth, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert 0 < data["berth_m"] <= 100
    path = qgc_waypoints(tmp_path / "berth.waypoints", [tuple(p) for p in data["waypoints"]])  # type: ignore[misc]
    assert main(["check", str(path), cell, *opts, "--json"]) == 4
    capsys.readouterr()
    code = main(["check", str(path), cell, *opts, *berth, "--json"])
    out = capsys.readouterr().out
    assert code == 0, out
    report = json.loads(out)
    assert report["alarms"] == [] and any("berth" in f["rule"] for f in report["warnings"])



@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(25, 975), st.floats(25, 975)), min_size=2, max_size=6))
def test_the_corridor_lengths_of_one_search_are_the_corridors_own(pts) -> None:  # type: ignore[no-untyped-def]
    """One Dijkstra over the triangles for every goal, each channel pulled taut: within a metre of corridor_path's
    length (its A* may pick another channel of equal midpoint cost), never shorter than the straight line."""
    from usvmission.routing.exact import corridor_lengths

    xy = np.array([p for p in pts if SERPENT.point_ok(np.array(p))])
    if len(xy) < 2:
        return
    got = corridor_lengths(SERPENT, xy[0], xy[1:])
    for goal, length in zip(xy[1:], got):
        path = corridor_path(SERPENT, xy[0], goal)
        assert path is not None and np.isfinite(length)
        assert length == pytest.approx(float(np.hypot(*np.diff(path, axis=0).T).sum()), abs=1.0)
        assert length >= float(np.hypot(*(goal - xy[0]))) - 1e-6
