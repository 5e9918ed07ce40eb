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
    model = SimpleNamespace(frame=FRAME, area=SimpleNamespace(water=water))
    return model, np.column_stack([lon, lat]), route, islands


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 60))
def test_a_long_route_among_islands_keeps_its_nearest_islands(seed: int, n_islands: int) -> None:
    """
    The fence always fits Rover's storage, holds every leg, touches no leg; whatever is left out is named with why,
    and storage runs out on the farthest islands: the nearest island is always fenced.
    """
    model, lonlat, route, islands = islands_model(seed, n_islands)
    fences = build_fences(model, lonlat, 400.0, 255, 83)  # type: ignore[arg-type]
    items = fence_items(fences)
    assert FenceStorage().fits(items) and fences.storage_bytes == FenceStorage().items_bytes(items)
    held = shapely.buffer(route, 5.0)
    ix, iy = FRAME.to_xy(fences.inclusion[0][:, 0], fences.inclusion[0][:, 1])
    assert shapely.covers(shapely.buffer(shapely.Polygon(np.column_stack([ix, iy])), 1e-3), held)
    kept = []
    for ring in fences.exclusion:
        ex, ey = FRAME.to_xy(ring[:, 0], ring[:, 1])
        poly = shapely.Polygon(np.column_stack([ex, ey]))
        assert not shapely.intersects(poly, held)
        kept.append(float(shapely.distance(poly, route)))
    assert all(o.reason for o in fences.left_out)
    near = [float(shapely.distance(b, route)) for b in islands if shapely.distance(b, route) < 400.0]
    if near:
        assert fences.exclusion, "islands within the operating area and not one of them fenced"
        nearest = min(near)
        assert min(kept) <= nearest + 60.0  # the nearest island is fenced (its outline may sit a little inside it)
    room = [o.distance_m for o in fences.left_out if "no room" in o.reason]
    if room:
        assert min(room) >= min(kept)  # storage ran out on farther islands, never before a nearer one


def test_the_paper_mission_fits_and_keeps_every_island(paper_result) -> None:  # type: ignore[no-untyped-def]
    from usvmission.mission.export import mission_from_plan
    from usvmission.mission.items import MissionParams

    mission, fences = mission_from_plan(paper_result, MissionParams())
    assert fences is not None and FenceStorage().fits(mission.fence)
    assert len(fences.exclusion) >= 3 and not fences.left_out
