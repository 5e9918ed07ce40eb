"""Rover's fence storage in bytes, and fences built to fit it: nearest islands first, the route always held."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.geo import LocalFrame
from usvmission.mission.export import fence_items
from usvmission.mission.fence import build_fences
from usvmission.mission.fencestore import FenceStorage
from usvmission.mission.items import MissionItem, renumber
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType


def polygon_items(sizes: list[int]) -> tuple[MissionItem, ...]:
    items = [MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION, param1=float(n), x=k, y=k)
             for n in sizes for k in range(n)]
    return renumber(items, MissionType.FENCE)


@given(st.lists(st.integers(3, 40), min_size=1, max_size=8), st.integers(0, 3), st.booleans())
def test_bytes_follow_ardupilots_formula_and_the_end_marker(sizes: list[int], circles: int, ret: bool) -> None:
    store = FenceStorage()
    items = list(polygon_items(sizes))
    items += [MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_FENCE_CIRCLE_EXCLUSION, param1=50.0) for _ in range(circles)]
    if ret:
        items.append(MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_FENCE_RETURN_POINT))
    need = 4 + sum(2 + 8 * n for n in sizes) + 13 * circles + (9 if ret else 0)
    assert store.items_bytes(items) == need
    assert store.fits(items) == (need <= 671)


def test_the_measured_cases() -> None:
    """mavlink-facts 7.1: 64+9+10 refused (674), 24+59 crashes (672), 24+46+10 flew (650), one polygon of 83 fits."""
    store = FenceStorage()
    assert store.polygons_bytes([64, 9, 10]) == 674 and not store.fits(polygon_items([64, 9, 10]))
    assert store.polygons_bytes([24, 59]) == 672 and not store.fits(polygon_items([24, 59]))
    assert store.polygons_bytes([24, 46, 10]) == 650 and store.fits(polygon_items([24, 46, 10]))
    assert store.fits(polygon_items([83])) and not store.fits(polygon_items([84]))


FRAME = LocalFrame(0.0, 0.0, "tmerc")


def islands_model(seed: int, n_islands: int):  # type: ignore[no-untyped-def]
    """A long zigzag route of 50 waypoints through a sea of angular islands, as a model the fence builder reads."""
    rng = np.random.default_rng(seed)
    xs = np.linspace(0, 20_000, 50)
    ys = 600 * np.sin(xs / 1500.0)
    route = shapely.LineString(np.column_stack([xs, ys]))
    islands: list[shapely.Geometry] = []
    while len(islands) < n_islands:  # beside the route: 40-350 m off it, either side
        at = shapely.line_interpolate_point(route, rng.uniform(0, route.length))
        side = rng.choice([-1.0, 1.0])
        r = rng.uniform(30, 120)
        cx, cy = float(at.x), float(at.y) + side * (r + rng.uniform(40, 350))
        blob = shapely.Point(cx, cy).buffer(r, quad_segs=int(rng.integers(2, 8)))
        if shapely.distance(blob, route) > 30 and not any(shapely.intersects(blob, b) for b in islands):
            islands.append(blob)
    water = shapely.difference(shapely.box(-2000, -3000, 22_000, 3000), shapely.union_all(islands))
    lon, lat = FRAME.to_lonlat(xs, ys)
    model = SimpleNamespace(frame=FRAME, area=SimpleNamespace(water=water, land=shapely.union_all(islands)))
    return model, np.column_stack([lon, lat]), route, islands


def allowed_of(fences) -> shapely.Geometry:  # type: ignore[no-untyped-def]
    """The area a fence allows, in the test plane."""
    from usvmission.mission.fence import allowed_area

    return allowed_area(fences, FRAME)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 60))
def test_a_long_route_among_islands_lets_no_island_in(seed: int, n_islands: int) -> None:
    """
    Issue 30's invariant: the area the fence allows (inclusion less exclusions) holds no land, while the fence
    fits Rover's storage, holds every leg with 5 m to spare and no exclusion touches a leg; or, where no fence in
    the storage can keep the land out, the builder refuses and says so. (The old builder took its parts inside
    the route's buffer but wrote a coarser inclusion beyond it, and an exclusion only had to miss the route: this
    test fails on it.)
    """
    from usvmission.errors import FenceError

    model, lonlat, route, islands = islands_model(seed, n_islands)
    try:
        fences = build_fences(model, lonlat, 400.0, 255, 83)  # type: ignore[arg-type]
    except FenceError as exc:
        assert "fence storage keeps the charted land out" in str(exc)
        assert n_islands > 10  # a few islands always fit
        return
    items = fence_items(fences)
    assert FenceStorage().fits(items) and fences.storage_bytes == FenceStorage().items_bytes(items)
    held = shapely.buffer(route, 5.0)
    allowed = allowed_of(fences)
    assert shapely.covers(shapely.buffer(allowed, 1e-3), held)
    for ring in fences.exclusion:
        ex, ey = FRAME.to_xy(ring[:, 0], ring[:, 1])
        assert not shapely.intersects(shapely.Polygon(np.column_stack([ex, ey])), held)
    land_inside = float(shapely.area(shapely.intersection(allowed, shapely.union_all(islands))))
    assert land_inside < 1.0, land_inside
    assert fences.allowed_land_m2 < 1.0


def test_the_paper_mission_fence_lets_in_no_land_by_the_charts_own_features(paper_result) -> None:  # type: ignore[no-untyped-def]
    """The paper's mission on the demo chart: the fence fits, and what it allows holds no LNDARE, no DEPARE
    shallower than the vessel needs and no danger within the clearance, measured from the chart's features."""
    from usvmission.mission.export import mission_from_plan
    from usvmission.mission.fence import fence_allowed_unsafe, fence_frame
    from usvmission.mission.items import MissionParams

    mission, fences = mission_from_plan(paper_result, MissionParams())
    assert fences is not None and FenceStorage().fits(mission.fence)
    route = np.array([[mission.home_lon_deg, mission.home_lat_deg]] +
                     [[it.lon_deg, it.lat_deg] for it in mission.waypoints()])
    vessel = paper_result.spec.vessel
    by_class, _ = fence_allowed_unsafe(paper_result.model.chart, fences, fence_frame(paper_result.model, route), route,
                                       vessel.required_depth_m, vessel.hazard_clearance_m)
    assert "LNDARE" not in by_class and sum(by_class.values()) < 100.0, by_class


def test_each_part_of_a_split_mission_carries_its_own_fence(paper_result) -> None:  # type: ignore[no-untyped-def]
    """Split at 10 items, each part's fence (built for that part's route, so it may take a wider margin than the
    whole route's) holds that part's legs with 5 m to spare, fits the storage and lets in no charted land."""
    from usvmission.mission.export import missions_from_plan
    from usvmission.mission.fence import allowed_area, fence_frame
    from usvmission.mission.fence_area import fence_rings
    from usvmission.mission.items import MissionParams

    parts, whole = missions_from_plan(paper_result, MissionParams(item_limit=10))
    assert len(parts) > 2 and whole is not None
    whole_route = np.array([[parts[0].home_lon_deg, parts[0].home_lat_deg]])
    frame = fence_frame(paper_result.model, whole_route)
    land = shapely.union_all([frame.geometry_to_xy(g) for g in
                              paper_result.model.chart.layer("LNDARE").of_dimension(2).geometries])
    assert float(shapely.area(shapely.intersection(allowed_area(whole, frame), land))) < 1.0
    for part in parts:
        assert FenceStorage().fits(part.fence)
        rings = fence_rings(part.fence)
        polys = {k: [shapely.Polygon(np.column_stack(frame.to_xy(np.array(r)[:, 0], np.array(r)[:, 1])))
                     for inc, r in rings if inc == k] for k in (True, False)}
        assert len(polys[True]) == 1
        poly = shapely.difference(polys[True][0], shapely.union_all(polys[False])) if polys[False] else polys[True][0]
        pts = [(part.home_lon_deg, part.home_lat_deg)] + [(w.lon_deg, w.lat_deg) for w in part.waypoints()]
        px, py = frame.to_xy(np.array([p[0] for p in pts]), np.array([p[1] for p in pts]))
        assert shapely.covers(poly, shapely.buffer(shapely.LineString(np.column_stack([px, py])), 4.9))
        assert float(shapely.area(shapely.intersection(poly, land))) < 1.0
