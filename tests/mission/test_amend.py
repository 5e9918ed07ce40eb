"""The amended rest of a running mission: what is kept, what is added, removed, skipped and routed round."""

from __future__ import annotations

import math

import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.errors import AmendError
from usvmission.geo import metric_frame
from usvmission.mission.amend import Amendment, amend_mission, survey_lines
from usvmission.mission.items import Mission, MissionItem, renumber, waypoint
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.mission.resume import sensors_at

HOME = (21.83, 112.663)
FRAME = metric_frame(HOME[1], HOME[0])


def at(x: float, y: float) -> tuple[float, float]:
    lon, lat = FRAME.to_lonlat([x], [y])
    return float(lat[0]), float(lon[0])


def xy(lat: float, lon: float) -> tuple[float, float]:
    x, y = FRAME.to_xy([lon], [lat])
    return float(x[0]), float(y[0])


def mission(points: list[tuple[float, float]], lines: bool = False) -> Mission:
    """Waypoints at metric points; with ``lines`` a relay on after every odd waypoint and off after every even one."""
    home = MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=round(HOME[0] * 1e7), y=round(HOME[1] * 1e7))
    items = [home]
    for k, p in enumerate(points, 1):
        items.append(waypoint(*at(*p), 0.0, 5.0))
        if lines:
            items.append(MissionItem(0, MavFrame.MISSION, MavCmd.DO_SET_RELAY, param1=0, param2=k % 2))
    return Mission(HOME[0], HOME[1], renumber(items, MissionType.MISSION), cruise_speed_mps=2.5)


def straight(a: tuple[float, float], b: tuple[float, float]) -> list[tuple[float, float]]:
    return []


def waypoints_xy(m: Mission) -> list[tuple[float, float]]:
    return [xy(it.lat_deg, it.lon_deg) for it in m.waypoints()]


LINE = [(0, -60), (300, -60), (300, -100), (0, -100), (0, -140), (300, -140)]


def test_the_items_before_the_current_one_are_kept_as_held_and_an_added_point_goes_where_it_costs_least() -> None:
    held = mission([(0, 0), (500, 0), (500, 500), (0, 500)])
    out = amend_mission(held, 2, at(200, 0), Amendment(add=(at(520, 250) + (10.0,),)), straight)
    assert out.mission.items[:2] == held.items[:2] and out.current == 2
    pts = waypoints_xy(out.mission)
    assert [tuple(round(v) for v in p) for p in pts] == [(0, 0), (500, 0), (520, 250), (500, 500), (0, 500)]
    (seq,) = out.added
    assert out.mission.items[seq].param1 == 10.0  # its hold
    assert out.origin[seq] == -1 and out.rerouted == 2  # the two new legs went to the router


def test_a_removed_waypoint_is_not_visited_and_the_new_leg_is_routed() -> None:
    held = mission([(0, 0), (500, 0), (500, 500), (0, 500)])
    asked: list[tuple[tuple[float, float], tuple[float, float]]] = []

    def route(a: tuple[float, float], b: tuple[float, float]) -> list[tuple[float, float]]:
        asked.append((a, b))
        return [at(250, 250)]

    out = amend_mission(held, 2, at(200, 0), Amendment(remove=(3,)), route)
    assert [tuple(round(v) for v in p) for p in waypoints_xy(out.mission)] == [(0, 0), (500, 0), (250, 250), (0, 500)]
    assert out.removed == (3,) and len(asked) == 1
    assert [tuple(round(v) for v in xy(*p)) for p in asked[0]] == [(500, 0), (0, 500)]


def test_the_commands_after_a_removed_waypoint_are_kept() -> None:
    held = mission([(0, 0), (500, 0), (500, 500), (0, 500)])
    speed = MissionItem(0, MavFrame.MISSION, MavCmd.DO_CHANGE_SPEED, param1=1, param2=1.5)
    items = [*held.items[:4], speed, *held.items[4:]]  # the speed changes on reaching (500, 500)
    held = Mission(HOME[0], HOME[1], renumber(items, MissionType.MISSION))
    out = amend_mission(held, 2, at(200, 0), Amendment(remove=(3,)), straight)
    assert [it.command for it in out.mission.items[2:]] == [MavCmd.NAV_WAYPOINT, MavCmd.DO_CHANGE_SPEED,
                                                            MavCmd.NAV_WAYPOINT]


def test_items_already_passed_or_unknown_lines_are_refused_in_one_line() -> None:
    held = mission(LINE, lines=True)
    with pytest.raises(AmendError, match="item 1 cannot be removed: already passed"):
        amend_mission(held, 5, at(300, -80), Amendment(remove=(1,)), straight)
    with pytest.raises(AmendError, match="the mission has 3 lines"):
        amend_mission(held, 5, at(300, -80), Amendment(skip_lines=(4,)), straight)
    with pytest.raises(AmendError, match="survey line 1 .* was already surveyed"):
        amend_mission(held, 7, at(150, -100), Amendment(skip_lines=(1,)), straight)
    with pytest.raises(AmendError, match="ends survey line 2: skip the line"):
        amend_mission(held, 5, at(300, -80), Amendment(remove=(7,)), straight)


def test_a_skipped_line_loses_its_sensor_commands_and_the_other_lines_are_still_sensed() -> None:
    held = mission(LINE, lines=True)
    lines = survey_lines(held)
    assert len(lines) == 3
    out = amend_mission(held, 5, at(300, -80), Amendment(skip_lines=(2,)), straight)
    kept = survey_lines(out.mission)
    assert len(kept) == 2  # lines 1 (passed, in the prefix) and 3
    ends = [xy(out.mission.items[b].lat_deg, out.mission.items[b].lon_deg) for _, b in kept]
    assert [tuple(round(v) for v in p) for p in ends] == [(300, -60), (300, -140)]
    last = out.mission.items[-1]
    assert last.command == MavCmd.DO_SET_RELAY and last.param2 == 0  # off at the end, as planned


def test_skipping_the_line_being_sailed_switches_its_sensor_off_at_once() -> None:
    held = mission(LINE, lines=True)
    out = amend_mission(held, 7, at(150, -100), Amendment(skip_lines=(2,)), straight)
    first = out.mission.items[7]
    assert first.command == MavCmd.DO_SET_RELAY and first.param2 == 0
    on, _ = sensors_at(out.mission.items, next(it.seq for it in out.mission.items[8:] if it.command == MavCmd.NAV_WAYPOINT))
    assert not on  # the transit to the next line is sailed with the relay off


def test_a_no_go_area_drops_the_waypoints_in_it_and_sends_the_legs_across_it_to_the_router() -> None:
    held = mission([(0, 0), (500, 0), (500, 500), (0, 500)])
    area = shapely.Point(FRAME.to_lonlat([500], [500])[0][0], FRAME.to_lonlat([500], [500])[1][0]).buffer(0.0005)
    legs: list[tuple[tuple[float, float], tuple[float, float]]] = []

    def route(a: tuple[float, float], b: tuple[float, float]) -> list[tuple[float, float]]:
        legs.append((a, b))
        return [at(300, 300)]

    out = amend_mission(held, 2, at(200, 0), Amendment(avoid=(area,), clearance_m=30.0), route)
    assert out.in_no_go == (3,) and out.removed == (3,)
    assert [tuple(round(v) for v in p) for p in waypoints_xy(out.mission)] == [(0, 0), (500, 0), (300, 300), (0, 500)]
    assert len(legs) == 1 and "no-go area" in out.notes[0]


def test_a_router_way_into_the_no_go_area_is_refused() -> None:
    held = mission([(0, 0), (500, 0), (0, 0)])
    lon, lat = FRAME.to_lonlat([250], [0])
    area = shapely.Point(float(lon[0]), float(lat[0])).buffer(0.0002)
    with pytest.raises(AmendError, match="enters the no-go area"):
        amend_mission(held, 2, at(50, 0), Amendment(avoid=(area,)), straight)


def test_a_task_point_in_the_no_go_area_and_a_mission_with_jumps_are_refused() -> None:
    held = mission([(0, 0), (500, 0)])
    lon, lat = FRAME.to_lonlat([250], [100])
    area = shapely.Point(float(lon[0]), float(lat[0])).buffer(0.0005)
    with pytest.raises(AmendError, match="lies in the no-go area"):
        amend_mission(held, 2, at(50, 0), Amendment(add=(at(250, 100) + (0.0,),), avoid=(area,)), straight)
    jump = MissionItem(0, MavFrame.MISSION, MavCmd.DO_JUMP, param1=1, param2=2)
    looped = Mission(HOME[0], HOME[1], renumber([*held.items, jump], MissionType.MISSION))
    with pytest.raises(AmendError, match="DO_JUMP"):
        amend_mission(looped, 2, at(50, 0), Amendment(add=(at(250, 100) + (0.0,),)), straight)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(3, 9), current=st.integers(1, 8), seed=st.integers(0, 10_000),
       adds=st.lists(st.tuples(st.floats(-500, 500), st.floats(-500, 500)), max_size=3),
       drop=st.sets(st.integers(1, 9), max_size=3))
def test_amending_keeps_the_prefix_the_order_of_what_stays_and_every_added_point(
        n: int, current: int, seed: int, adds: list[tuple[float, float]], drop: set[int]) -> None:
    import random

    rng = random.Random(seed)
    held = mission([(rng.uniform(-500, 500), rng.uniform(-500, 500)) for _ in range(n)])
    current = min(current, n)
    remove = tuple(sorted(s for s in drop if current <= s <= n))
    change = Amendment(add=tuple(at(x, y) + (0.0,) for x, y in adds), remove=remove)
    if change.empty():
        return
    out = amend_mission(held, current, at(0, 0), change, straight)
    m = out.mission
    assert m.items[:current] == held.items[:current]
    kept = [o for o in out.origin[current:] if o >= 0]
    assert kept == [s for s in range(current, n + 1) if s not in remove]  # the rest's order, less what was removed
    for seq, o in enumerate(out.origin):
        if o >= 0:
            assert m.items[seq].same_as(held.items[o])
    got = [xy(m.items[s].lat_deg, m.items[s].lon_deg) for s in out.added]
    assert len(got) == len(adds)
    for p in adds:  # each added point once, where it was asked (to a centimetre)
        assert sum(math.dist(p, g) < 0.05 for g in got) >= 1
    assert all(math.isfinite(it.lat_deg) for it in m.waypoints())
