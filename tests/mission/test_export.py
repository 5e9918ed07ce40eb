"""The exported mission of the paper's scenario: items, turns, fences, limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from usvmission.errors import MissionLimitError
from usvmission.mission.export import mission_from_plan
from usvmission.mission.items import MissionParams, to_e7
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType


@pytest.fixture(scope="module")
def paper_mission(paper_result):  # type: ignore[no-untyped-def]
    return mission_from_plan(paper_result, MissionParams())


def test_item_layout(paper_result, paper_mission) -> None:  # type: ignore[no-untyped-def]
    """Home at seq 0, speed change, NAV_WAYPOINTs in GLOBAL_RELATIVE_ALT_INT with arrived radius and dwell."""
    mission, _ = paper_mission
    items = mission.items
    assert [it.seq for it in items] == list(range(len(items)))
    assert items[0].command == MavCmd.NAV_WAYPOINT and items[0].current == 1
    assert (items[0].x, items[0].y) == (to_e7(21.83), to_e7(112.663))
    assert items[1].command == MavCmd.DO_CHANGE_SPEED and items[1].param2 == 2.5
    for it in items[2:]:
        assert it.command == MavCmd.NAV_WAYPOINT and it.frame == MavFrame.GLOBAL_RELATIVE_ALT_INT
        assert it.z == 0 and it.param2 == 10.0 and math.isnan(it.param4)
    spec = paper_result.spec
    for task in spec.tasks:
        it = items[mission.task_items[task.name]]
        assert (it.x, it.y) == (to_e7(task.lat_deg), to_e7(task.lon_deg)), "task point must be an exact waypoint"
        assert it.param1 == task.dwell_s
    assert items[-1].x == to_e7(spec.goal.lat_deg) and mission.vehicle_params["WP_RADIUS"] == 10.0


def test_px4_dialect_has_no_home(paper_result) -> None:  # type: ignore[no-untyped-def]
    """PX4: the first item is the speed change."""
    mission, _ = mission_from_plan(paper_result, MissionParams(dialect="px4", item_limit=500))
    assert mission.items[0].command == MavCmd.DO_CHANGE_SPEED


def test_item_limit(paper_result) -> None:  # type: ignore[no-untyped-def]
    """Too many items: a clear error naming the limit."""
    with pytest.raises(MissionLimitError, match="accepts 10"):
        mission_from_plan(paper_result, MissionParams(item_limit=10))


def test_waypoints_and_legs_in_navigable_water(paper_result, paper_mission) -> None:  # type: ignore[no-untyped-def]
    """Every NAV_WAYPOINT is in navigable water and every leg between them stays clear (shapely)."""
    mission, _ = paper_mission
    model = paper_result.model
    pts = [(mission.home_lon_deg, mission.home_lat_deg)] + [(w.lon_deg, w.lat_deg) for w in mission.waypoints()]
    xy = np.column_stack(model.frame.to_xy(*np.array(pts).T))
    water = model.area.water
    shapely.prepare(water)
    assert shapely.covers(water, shapely.points(xy)).all()
    legs = [shapely.LineString([a, b]) for a, b in zip(xy[:-1], xy[1:])]
    assert shapely.covers(water, legs).all()


def test_densified_arcs_within_tolerance(paper_result) -> None:  # type: ignore[no-untyped-def]
    """Arc points lie on the turn arc and no chord strays beyond the tolerance."""
    tol = 0.5
    densified = 0
    for turn in paper_result.route.turns:
        if not (turn.arc_safe and turn.turn.feasible):
            continue
        arc = turn.turn.arc(tol)
        centre = np.array(turn.turn.centre_xy)
        r = turn.turn.turn_radius_m
        assert np.allclose(np.hypot(*(arc - centre).T), r, rtol=1e-9)
        mids = 0.5 * (arc[1:] + arc[:-1])
        assert (r - np.hypot(*(mids - centre).T) <= tol + 1e-9).all()
        densified += 1
    assert densified > 0


def test_fences(paper_result, paper_mission) -> None:  # type: ignore[no-untyped-def]
    """Inclusion contains every leg; no exclusion polygon holds a waypoint or crosses a leg; <= 255 vertices."""
    mission, fences = paper_mission
    assert fences is not None and mission.fence
    assert all(it.mission_type == MissionType.FENCE for it in mission.fence)
    pts = [(mission.home_lon_deg, mission.home_lat_deg)] + [(w.lon_deg, w.lat_deg) for w in mission.waypoints()]
    route = shapely.LineString(pts)
    for ring in fences.inclusion:
        assert 3 <= len(ring) <= 255
        assert shapely.covers(shapely.buffer(shapely.Polygon(ring), 1e-7), route)
    for ring in fences.exclusion:
        assert 3 <= len(ring) <= 255
        assert not shapely.intersects(shapely.Polygon(ring), route)
    total = sum(len(r) for r in (*fences.inclusion, *fences.exclusion))
    assert total <= MissionParams().fence_total_vertices
    assert len(mission.rally) == 1 and mission.rally[0].command == MavCmd.NAV_RALLY_POINT


def test_degE7_rounding_not_truncation() -> None:
    """0.99999999e-7 rounds up; negative coordinates round symmetrically."""
    assert to_e7(21.00000009) == 210000001
    assert to_e7(-122.00000009) == -1220000001
