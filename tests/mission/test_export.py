"""The exported mission of the paper's scenario: items, turns, fences, limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

from tests.conftest import ROOT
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


def test_every_item_has_its_eta_from_the_plans_own_times(paper_result, paper_mission) -> None:  # type: ignore[no-untyped-def]
    """Issue 34: home at 0; each route waypoint when the plan's leg times reach it (holds included); arc points
    between by distance; a command item at the time of the waypoint before it; never going back."""
    mission, _ = paper_mission
    etas = mission.etas()
    assert etas is not None and len(etas) == len(mission.items) and etas[0] == 0.0
    assert all(b >= a for a, b in zip(etas, etas[1:]))
    times = paper_result.leg_times_s()
    assert etas[-1] == pytest.approx(times[-1][1] - times[0][0], abs=0.1)  # the goal when the last leg ends
    for name, seq in mission.task_items.items():  # a task point when its leg ends (its hold after it)
        point = next(k for k, p in paper_result.route.stops.items() if p.name == name)
        assert etas[seq] == pytest.approx(times[point - 1][1] - times[0][0], abs=0.1)
    for k, it in enumerate(mission.items[1:], 1):
        if it.command != MavCmd.NAV_WAYPOINT:
            assert etas[k] == etas[k - 1]


def test_etas_go_into_the_plan_and_rtz_and_come_back(paper_mission, tmp_path) -> None:  # type: ignore[no-untyped-def]
    from lxml import etree

    from usvmission.mission.formats.qgc_plan import read_plan, write_plan
    from usvmission.mission.formats.rtz import dumps
    from usvmission.mission.routepoints import route_points

    mission, _ = paper_mission
    write_plan(mission, tmp_path / "m.plan")
    back = read_plan(tmp_path / "m.plan")
    assert back.eta_s == pytest.approx(mission.eta_s, abs=0.05)
    # with a departure, the RTZ has each waypoint's calculated ETA (RTZ 1.0 spells it sheduleElement)
    from dataclasses import replace
    depart = 1797858000.0  # 2026-12-21T13:00:00Z
    rtz = etree.fromstring(dumps(route_points(replace(mission, depart_s=depart)), "m", 30.0,
                                 depart_s=depart).encode())
    ns = {"r": "http://www.cirm.org/RTZ/1/0"}
    etas = [e.get("eta") for e in rtz.findall("r:schedules/r:schedule/r:calculated/r:sheduleElement", ns)]
    assert len(etas) == len(route_points(mission)) and etas[0] == "2026-12-21T13:00:00Z"
    assert all(b >= a for a, b in zip(etas, etas[1:]))
    schema = etree.XMLSchema(etree.parse(str(ROOT.parent / "shared" / "reference" / "rtz" / "RTZ_Schema_version_1_0.xsd")))
    assert schema.validate(rtz), schema.error_log


def test_a_mission_changed_since_keeps_no_stale_etas(paper_mission) -> None:  # type: ignore[no-untyped-def]
    from dataclasses import replace

    mission, _ = paper_mission
    assert replace(mission, items=mission.items[:-1]).etas() is None
