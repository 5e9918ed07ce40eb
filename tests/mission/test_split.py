"""Splitting a mission over the vehicle's item limit (usvmission.mission.split)."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.errors import MissionLimitError
from usvmission.mission.actions import parse_line_action
from usvmission.mission.items import Mission, MissionItem, renumber, to_e7, waypoint
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.mission.split import split_mission

ON = parse_line_action("DO_SET_RELAY,0,1").item()
OFF = parse_line_action("DO_SET_RELAY,0,0").item()


def _mission(marks: list[int]) -> Mission:
    """Home, a speed change, then waypoints; mark 1 puts the sensor on after a waypoint, 2 off, 0 nothing."""
    items = [MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=to_e7(10.0), y=to_e7(20.0)),
             MissionItem(0, MavFrame.MISSION, MavCmd.DO_CHANGE_SPEED, param1=1.0, param2=2.0, param3=-1.0)]
    for k, mark in enumerate(marks):
        items.append(waypoint(10.0 + k * 1e-4, 20.0, 0.0, 5.0))
        items.extend({0: [], 1: [ON], 2: [OFF]}[mark])
    return Mission(10.0, 20.0, renumber(items, MissionType.MISSION), task_items={"last": len(items) - 1 - (marks[-1] != 0)})


def _sensor_at_waypoints(missions: tuple[Mission, ...]) -> list[bool]:
    """Whether the sensor runs when each waypoint (after home) is reached, the missions flown one after another."""
    out = []
    for m in missions:
        on = False
        for it in m.items[1:]:
            if it.command == MavCmd.NAV_WAYPOINT:
                out.append(on)
            elif it.same_as(ON):
                on = True
            elif it.same_as(OFF):
                on = False
    return out


@settings(max_examples=150, deadline=None)
@given(st.lists(st.integers(0, 2), min_size=1, max_size=80), st.integers(6, 40))
def test_parts_fit_join_and_keep_the_sensor_state(marks: list[int], limit: int) -> None:
    # the sensor alternates on and off, as a survey's lines do
    state, clean = False, []
    for m in marks:
        clean.append(0 if m == 0 else (2 if state else 1))
        state = state if m == 0 else not state
    whole = _mission(clean)
    parts = split_mission(whole, limit, [(ON, OFF)])
    assert all(len(p.items) <= limit for p in parts)
    assert (len(parts) == 1) == (len(whole.items) <= limit)
    sailed = [(w.x, w.y) for p in parts for w in p.waypoints()]
    assert sailed == [(w.x, w.y) for w in whole.waypoints()]
    for a, b in zip(parts[:-1], parts[1:]):  # each starts where the last ended, and the sensor is off at each end
        assert (b.items[0].x, b.items[0].y) == (a.waypoints()[-1].x, a.waypoints()[-1].y)
        assert _sensor_at_waypoints((a,))[-1] is False or a.items[-1].same_as(OFF)
    assert _sensor_at_waypoints(parts) == _sensor_at_waypoints((whole,))
    assert [it.seq for p in parts for it in p.items] == [k for p in parts for k in range(len(p.items))]
    last = parts[-1]
    assert last.items[last.task_items["last"]].x == whole.items[whole.task_items["last"]].x


def test_a_limit_with_no_room_for_a_waypoint_and_its_action_is_refused() -> None:
    with pytest.raises(MissionLimitError, match="item limit of 4"):
        split_mission(_mission([1, 2, 1, 2]), 4, [(ON, OFF)])


def test_a_mission_within_the_limit_is_returned_whole() -> None:
    whole = _mission([1, 0, 2])
    assert split_mission(whole, len(whole.items), [(ON, OFF)]) == (whole,)


@pytest.mark.parametrize(("text", "why"), [("DO_JUMP,1", "the command is one of"), ("DO_SET_RELAY,a", "numbers"),
                                           ("DO_SET_SERVO,1,2,3", "takes 1 to 2")])
def test_bad_line_actions_name_the_text(text: str, why: str) -> None:
    with pytest.raises(ValueError, match=why):
        parse_line_action(text)
