"""
The chart-safety examples of enc-safety.md on the real cells.

Each route is judged from the chart directly - the cell read again with pyogrio, the features measured with
shapely in a transverse Mercator frame of pyproj's - not from the planner's model.
"""

from __future__ import annotations

import functools
import re

import numpy as np
import pyogrio
import pyproj
import pytest
import shapely

from tests.conftest import shared_cell
from usvmission.charts.reader import read_chart
from usvmission.errors import BlockedPointError, NoPathError
from usvmission.grid.model import build_model
from usvmission.routing.route import plan_route
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile

CLEARANCE_M = 20.0
STRUCTURES = ("SLCONS", "PONTON", "HULKES", "MORFAC", "PILPNT", "OFSPLF", "BCNLAT", "BCNSPP", "DRYDOC", "FLODOC")


@functools.lru_cache(maxsize=4)
def _chart(cell: str):  # type: ignore[no-untyped-def]
    return read_chart(shared_cell(f"{cell}.000"))


def _vessel(air_draft_m: float = 3.0) -> VesselProfile:
    return VesselProfile(draft_m=2.0, under_keel_m=0.5, hazard_clearance_m=CLEARANCE_M, air_draft_m=air_draft_m)


def _route(cell: str, a: tuple[float, float], b: tuple[float, float], air_draft_m: float = 3.0, margin: float = 0.02):
    w, e = min(a[1], b[1]) - margin, max(a[1], b[1]) + margin
    s, n = min(a[0], b[0]) - margin, max(a[0], b[0]) + margin
    model = build_model(_chart(cell), _vessel(air_draft_m), parse_hex_side("15 m"), (w, s, e, n))
    return plan_route(model, a, b)


def _raw(cell: str, layer: str) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Geometries and fields of one layer, straight from GDAL."""
    path = shared_cell(f"{cell}.000")
    if layer not in {str(r[0]) for r in pyogrio.list_layers(path)}:
        return np.empty(0, dtype=object), {}
    meta, _, wkb, values = pyogrio.raw.read(path, layer=layer)
    return shapely.from_wkb(wkb), {str(f): v for f, v in zip(meta["fields"], values)}


def fence_frame(lonlat: np.ndarray) -> pyproj.Transformer:
    lon0, lat0 = lonlat.mean(axis=0)
    return pyproj.Transformer.from_crs("EPSG:4326", f"+proj=tmerc +lon_0={lon0} +lat_0={lat0} +datum=WGS84",
                                       always_xy=True)


def _distance_m(route_lonlat: np.ndarray, geoms: np.ndarray) -> np.ndarray:
    """Distance in metres from the route line to each geometry."""
    t = fence_frame(route_lonlat)
    line = shapely.LineString(np.column_stack(t.transform(route_lonlat[:, 0], route_lonlat[:, 1])))
    geoms = shapely.transform(shapely.force_2d(geoms), lambda xy: np.column_stack(t.transform(xy[:, 0], xy[:, 1])))
    return shapely.distance(line, geoms)


def _structure_clearance(cell: str, route_lonlat: np.ndarray) -> float:
    found = [_raw(cell, name)[0] for name in STRUCTURES]
    geoms = np.concatenate([g for g in found if g.size])
    return float(_distance_m(route_lonlat, geoms).min())


@pytest.mark.parametrize(("cell", "a", "b"), [
    ("US5WA22M", (47.295953, -122.422395), (47.29651, -122.424909)),   # across a pontoon and a pier
    ("US5WA22M", (47.270586, -122.37547), (47.270429, -122.373901)),   # across always-dry piers
    ("US4MD81M", (38.408999, -76.389854), (38.403031, -76.384719)),    # across the Cove Point pier
])
def test_structure_examples_keep_clear_or_are_refused(cell: str, a: tuple[float, float], b: tuple[float, float]) -> None:
    try:
        route = _route(cell, a, b)
    except (BlockedPointError, NoPathError) as exc:
        message = str(exc)
        assert "\n" not in message
        # refused: the message names the structure class, and the chart agrees it is that close
        named = re.search(r"from (\w+) ", message)
        assert named and named.group(1) in STRUCTURES, message
        point = a if "start" in message.split()[0] else b
        geoms = _raw(cell, named.group(1))[0]
        near = _distance_m(np.array([[point[1], point[0]], [point[1] + 1e-9, point[0]]]), geoms).min()
        assert near < CLEARANCE_M
        return
    assert _structure_clearance(cell, route.lonlat) >= CLEARANCE_M / 2


def test_cove_point_pair_with_ends_moved_clear_routes_round_the_pier() -> None:
    # the Cove Point pair, each end moved to the nearest navigable cell (12 m and 39 m): round the pier
    a, b = (38.409103, -76.389853), (38.403225, -76.38435)
    route = _route("US4MD81M", a, b)
    assert _structure_clearance("US4MD81M", route.lonlat) >= CLEARANCE_M / 2
    straight = np.array([[a[1], a[0]], [b[1], b[0]]])
    assert _structure_clearance("US4MD81M", straight) < CLEARANCE_M / 2  # the straight line would not keep clear
    t = fence_frame(straight)
    direct = np.hypot(*np.subtract(*[t.transform(*p) for p in straight]))
    assert route.length_m > 1.1 * direct  # a detour, not the straight line


def _bridge_low(cell: str, limit_m: float) -> np.ndarray:
    geoms, f = _raw(cell, "BRIDGE")
    clearance = np.array([np.nan if v is None else float(v) for v in f["VERCLR"]])
    return geoms[np.isnan(clearance) | (clearance < limit_m)]


def test_bay_bridge_trestle_is_not_crossed() -> None:
    route = _route("US4MD81M", (38.99242, -76.3934), (38.998703, -76.388878))
    low = _bridge_low("US4MD81M", 3.0 + 1.0)
    assert _distance_m(route.lonlat, low).min() >= CLEARANCE_M / 2


@pytest.mark.parametrize(("a", "b", "span_m"), [
    ((38.997899, -76.38057), (38.99099, -76.383195), 55.4),
    ((38.992353, -76.356943), (38.985452, -76.359599), 17.6),
])
def test_bay_bridge_spans_pass_for_a_small_air_draft_only(a: tuple[float, float], b: tuple[float, float], span_m: float) -> None:
    route = _route("US4MD81M", a, b, air_draft_m=3.0)
    geoms, f = _raw("US4MD81M", "BRIDGE")
    clearance = np.array([np.nan if v is None else float(v) for v in f["VERCLR"]])
    crossed = shapely.intersects(shapely.LineString(route.lonlat), geoms)
    assert crossed.any()
    assert np.nanmin(clearance[crossed]) == pytest.approx(span_m, abs=0.05)
    with pytest.raises(NoPathError):
        _route("US4MD81M", a, b, air_draft_m=60.0)


def test_lane_example_no_longer_runs_against_the_lane() -> None:
    route = _route("US5WA22M", (47.32052, -122.44179), (47.3, -122.475))
    geoms, f = _raw("US5WA22M", "TSSLPT")
    orient = float(f["ORIENT"][0])
    t = fence_frame(route.lonlat)
    x, y = t.transform(route.lonlat[:, 0], route.lonlat[:, 1])
    lane = shapely.transform(geoms[0], lambda xy: np.column_stack(t.transform(xy[:, 0], xy[:, 1])))
    against_m = 0.0
    for k in range(len(x) - 1):
        leg = shapely.LineString([(x[k], y[k]), (x[k + 1], y[k + 1])])
        course = np.degrees(np.arctan2(x[k + 1] - x[k], y[k + 1] - y[k])) % 360
        off = abs((course - orient + 180) % 360 - 180)
        if off > 90:
            against_m += float(shapely.intersection(leg, lane).length)
    assert against_m < 1.0


def test_restricted_areas_are_reported_with_metres_inside() -> None:
    from usvmission.routing.passage import passage

    a, b = (38.660976, -76.473828), (38.66158, -76.464669)
    route = _route("US4MD81M", a, b)
    model = build_model(_chart("US4MD81M"), _vessel(), parse_hex_side("15 m"),
                        (a[1] - 0.02, a[0] - 0.02, b[1] + 0.02, b[0] + 0.02))
    found = passage(model, route.xy).areas
    nrl = [p for p in found if p.object_class == "MIPARE"]
    assert nrl and "8" in nrl[0].restrn.split(",")
    geoms, f = _raw("US4MD81M", "MIPARE")
    t = fence_frame(route.lonlat)
    line = shapely.LineString(np.column_stack(t.transform(route.lonlat[:, 0], route.lonlat[:, 1])))
    inside = max(shapely.intersection(line, shapely.transform(g, lambda xy: np.column_stack(t.transform(xy[:, 0], xy[:, 1])))).length
                 for g in geoms)
    assert nrl[0].inside_m == pytest.approx(inside, rel=0.02)


def test_closed_policy_refuses_a_start_inside_with_the_area_named() -> None:
    from usvmission.charts.rules import AreaPolicy

    policy = AreaPolicy(military="closed", entry_restricted="closed")
    a = (38.660976, -76.473828)
    model = build_model(_chart("US4MD81M"), _vessel(), parse_hex_side("50 m"),
                        (a[1] - 0.02, a[0] - 0.02, a[1] + 0.02, a[0] + 0.02), policy=policy)
    with pytest.raises(BlockedPointError, match="inside MIPARE 'Naval Research Laboratory"):
        model.check_point("start", *a)


def test_shoal_soundings_are_dangers() -> None:
    from usvmission.charts.rules import obstacles

    chart = _chart("US5WA22M")
    found = [f for f in obstacles(chart, _vessel()) if f.rule == "shoal sounding"]
    geoms, f = _raw("US5WA22M", "SOUNDG")
    z = shapely.get_coordinates(np.asarray(geoms), include_z=True)[:, 2]
    assert len(found) == int((z < 2.5).sum()) > 0


def test_zoc_allowance_shrinks_the_water_and_the_report_lists_the_zones() -> None:
    from dataclasses import replace

    from usvmission.routing.passage import passage

    a, b = (38.99242, -76.3934), (38.998703, -76.388878)
    box = (a[1] - 0.03, a[0] - 0.03, b[1] + 0.03, b[0] + 0.03)
    plain = build_model(_chart("US4MD81M"), _vessel(), parse_hex_side("25 m"), box)
    zoc = build_model(_chart("US4MD81M"), replace(_vessel(), zoc=True), parse_hex_side("25 m"), box)
    assert zoc.area.water.area < plain.area.water.area
    assert shapely.covers(shapely.buffer(plain.area.water, 0.01), zoc.area.water)  # zones joined at 1 mm precision
    route = plan_route(plain, a, b)
    found = passage(plain, route.xy)
    assert sum(found.zoc_m.values()) == pytest.approx(route.length_m, rel=0.01)
    # the zones crossed are judged from M_QUAL as GDAL reads it
    geoms, f = _raw("US4MD81M", "M_QUAL")
    crossed = shapely.intersects(shapely.LineString(route.lonlat), geoms)
    names = {"1": "A1", "2": "A2", "3": "B", "4": "C", "5": "D", "6": "U"}
    assert set(found.zoc_m) == {names[str(int(c))] for c in np.asarray(f["CATZOC"])[crossed]}


def test_safe_turn_arcs_lie_in_navigable_water() -> None:
    """Every arc marked safe stays in the water polygon (judged on geometry, not on grid cells)."""
    rng = np.random.default_rng(7)
    model = build_model(_chart("US5WA22M"), _vessel(), parse_hex_side("15 m"), (-122.47, 47.25, -122.38, 47.30))
    water = model.area.water
    shapely.prepare(water)
    rr, cc = np.nonzero(model.env.navigable)
    checked = 0
    for _ in range(40):
        i, j = rng.integers(0, rr.size, 2)
        lon, lat = model.frame.to_lonlat(*model.grid.centre(np.array([rr[i], rr[j]]), np.array([cc[i], cc[j]])))
        try:
            route = plan_route(model, (lat[0], lon[0]), (lat[1], lon[1]))
        except NoPathError:
            continue
        for t in route.turns:
            if t.arc_safe:
                arc = t.turn.arc(0.5)
                alon, alat = t.frame.to_lonlat(arc[:, 0], arc[:, 1])
                x, y = model.frame.to_xy(alon, alat)
                assert shapely.covers(shapely.buffer(water, 0.5), shapely.LineString(np.column_stack([x, y])))
                checked += 1
    assert checked > 10
