"""
The monitor's state machine on scripted event streams with a fake clock: each way a watched mission ends is a
named transition (its Fault), and what is said once (a reboot, a lost link) is said once.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.errors import MonitorError
from usvmission.mission.mavenums import MissionState, RoverMode
from usvmission.vehicle.watch import (
    Back,
    Current,
    Fault,
    Heartbeat,
    Legs,
    Lost,
    MissionWatch,
    Position,
    Quiet,
    Reached,
    Text,
    WatchParams,
)

HOME = (21.83, 112.663)
WP1 = (21.84, 112.663)  # ~1.1 km north
WP2 = (21.84, 112.673)
AUTO, HOLD, MANUAL = int(RoverMode.AUTO), int(RoverMode.HOLD), int(RoverMode.MANUAL)


class Clock:
    """Wall time that moves only when told."""

    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def two_legs() -> Legs:
    return Legs({1: WP1, 2: WP2}, {1: HOME, 2: WP1}, {}, 2.0)


def watch(clock: Clock, **kw: float) -> MissionWatch:
    return MissionWatch(two_legs(), WatchParams(**kw), clock)


def running(w: MissionWatch, clock: Clock, t_s: float = 0.0) -> float:
    """Armed in AUTO on item 1, one position: the mission is seen running."""
    w.feed(Heartbeat(True, AUTO, False))
    w.feed(Current(1, MissionState.ACTIVE))
    w.feed(Position(t_s, *HOME))
    clock.t += 1
    return t_s


def fault_of(w: MissionWatch, *events: object) -> Fault:
    with pytest.raises(MonitorError) as info:
        for e in events:
            w.feed(e)  # type: ignore[arg-type]
    assert isinstance(info.value.fault, Fault)
    return info.value.fault


def test_a_mission_sailed_to_the_end_completes_with_its_own_duration() -> None:
    clock = Clock()
    w = watch(clock)
    running(w, clock, t_s=3600.0)  # the vehicle's clock has run an hour since boot
    for k, (t, p) in enumerate([(3700.0, WP1), (3800.0, WP2)], start=1):
        w.feed(Position(t, *p))
        w.feed(Reached(k))
    w.feed(Current(2, MissionState.COMPLETE))
    assert w.state.completed and w.state.reached == {1, 2} and w.phase == "complete"
    assert w.state.mission_s == pytest.approx(200.0)  # not the 3800 s since boot


def test_each_fault_is_its_own_transition() -> None:
    clock = Clock()
    # disarmed mid-mission
    w = watch(clock)
    running(w, clock)
    assert fault_of(w, Heartbeat(False, AUTO, False)) == Fault.DISARMED
    # a mode change away from AUTO
    w = watch(clock)
    running(w, clock)
    assert fault_of(w, Heartbeat(True, HOLD, False)) == Fault.LEFT_AUTO
    # aground, with where
    w = watch(clock)
    running(w, clock)
    with pytest.raises(MonitorError, match=r"aground at 21\.830000, 112\.663000") as info:
        w.feed(Text("Vehicle aground at 21.830000, 112.663000"))
    assert info.value.fault == Fault.AGROUND
    # silent
    w = watch(clock)
    running(w, clock)
    assert fault_of(w, Quiet(20.0, "Field Elevation Set: 0m")) == Fault.SILENT


def test_a_stopped_boat_is_not_progressing_only_once_the_vehicle_confirms_its_item() -> None:
    clock = Clock()
    w = watch(clock, stall_s=20.0)
    running(w, clock)
    for t in range(1, 40):  # no MISSION_CURRENT since: the loss of it must not time a finished leg
        w.feed(Position(float(t), *HOME))
    w.feed(Current(1, MissionState.ACTIVE))  # the vehicle says it is still on item 1
    assert fault_of(w, Position(41.0, *HOME), Position(42.0, *HOME), Position(43.0, *HOME)) == Fault.STALLED


def test_a_boat_held_at_its_fence_is_named() -> None:
    clock = Clock()

    def fence(lat: float, lon: float) -> tuple[bool, float]:  # the fence ends 100 m north of home
        north_m = (lat - HOME[0]) * 111_195.0
        return north_m < 100.0, abs(100.0 - north_m)

    w = MissionWatch(two_legs(), WatchParams(stall_s=20.0), clock, fence)
    running(w, clock)
    held = (HOME[0] + 98.5 / 111_195.0, HOME[1])
    with pytest.raises(MonitorError, match=r"held at the fence: it is 1\.5 m inside the fence edge and its next "
                                           r"waypoint \(item 1, \d+ m away\) is outside the fence") as info:
        for t in range(1, 60):
            w.feed(Position(float(t), *held))
            w.feed(Current(1, MissionState.ACTIVE))
    assert info.value.fault == Fault.FENCE


def test_a_disarmed_vehicle_that_never_started_is_named_not_armed() -> None:
    clock = Clock()
    w = watch(clock, stall_s=10.0)
    w.feed(Heartbeat(False, HOLD, False))
    clock.t = 5.0
    with pytest.raises(MonitorError, match=r"not armed \(it is in HOLD\)") as info:
        for t in range(0, 20):
            w.feed(Position(float(t), *HOME))
    assert info.value.fault == Fault.NOT_ARMED


def test_a_reboot_is_said_once_then_judged_by_what_the_vehicle_does() -> None:
    clock = Clock()
    w = watch(clock, reboot_grace_s=10.0)
    running(w, clock, t_s=500.0)
    w.feed(Reached(1))
    notes = w.feed(Lost("the vehicle closed the connection"))
    assert notes and "reconnecting" in notes[0]
    assert w.feed(Back()) == ["the link is back"]
    said = w.feed(Heartbeat(False, MANUAL, True))  # it is starting up again
    said += w.feed(Position(2.0, *WP1))  # its clock from zero: the same reboot, not a second one
    said += w.feed(Heartbeat(False, MANUAL, True))
    assert len(said) == 1 and "rebooted" in said[0] and "at item 2" in said[0]
    assert w.phase == "rebooted"
    w.feed(Heartbeat(False, MANUAL, False))  # up, disarmed: within the grace an operator may re-arm it
    clock.t += 9.0
    w.feed(Heartbeat(False, MANUAL, False))
    clock.t += 2.0
    with pytest.raises(MonitorError, match=r"rebooted at item 2 of 2 and is now disarmed in MANUAL: the mission "
                                           r"cannot go on by itself") as info:
        w.feed(Heartbeat(False, MANUAL, False))
    assert info.value.fault == Fault.REBOOTED
    assert w.state.transitions.count("rebooted") == 1


def test_a_vehicle_re_armed_in_auto_after_a_reboot_is_watched_to_the_end() -> None:
    clock = Clock()
    w = watch(clock)
    running(w, clock, t_s=500.0)
    w.feed(Position(1.0, *HOME))  # the clock went back: a reboot
    assert w.phase == "rebooted"
    assert "flying its mission again" in w.feed(Heartbeat(True, AUTO, False))[0]
    w.feed(Current(1, MissionState.ACTIVE))
    w.feed(Position(100.0, *WP1))
    w.feed(Reached(1))
    w.feed(Position(200.0, *WP2))
    w.feed(Reached(2))
    w.feed(Current(2, MissionState.COMPLETE))
    assert w.state.completed and w.state.mission_s == pytest.approx(100.0)  # from flying again to the end


def test_a_stale_complete_is_not_the_new_missions_end() -> None:
    clock = Clock()
    w = watch(clock, stall_s=10.0)
    w.feed(Heartbeat(True, AUTO, False))
    w.feed(Current(2, MissionState.COMPLETE))  # the previous mission, before this one was started
    assert not w.state.completed
    clock.t = 5.0
    with pytest.raises(MonitorError) as info:
        for t in range(0, 30):
            w.feed(Position(float(t), *HOME))
            w.feed(Current(2, MissionState.COMPLETE))
    assert info.value.fault == Fault.STALE_COMPLETE


@settings(max_examples=200, deadline=None)
@given(st.lists(st.sampled_from(["pos", "reached", "current", "hb", "text"]), max_size=60), st.integers(0, 2**16))
def test_reached_counts_only_the_missions_own_waypoints_whatever_the_order(kinds: list[str], seed: int) -> None:
    """Any stream of ordinary events: the watch either ends with a Fault or keeps reached within the waypoints,
    and its mission time never runs backwards."""
    import random

    rnd = random.Random(seed)
    clock = Clock()
    w = watch(clock)
    t = 0.0
    last_mission_s = 0.0
    try:
        for kind in kinds:
            clock.t += rnd.random()
            if kind == "pos":
                t += rnd.random() * 5
                w.feed(Position(t, *rnd.choice([HOME, WP1, WP2])))
            elif kind == "reached":
                w.feed(Reached(rnd.randint(0, 4)))
            elif kind == "current":
                w.feed(Current(rnd.randint(0, 3), rnd.choice(list(MissionState))))
            elif kind == "hb":
                w.feed(Heartbeat(True, AUTO, False))
            else:
                w.feed(Text("Reached waypoint #1"))
            assert w.state.reached <= {1, 2}
            assert w.state.mission_s >= last_mission_s and not math.isnan(w.state.mission_s)
            last_mission_s = w.state.mission_s
    except MonitorError as exc:
        assert isinstance(exc.fault, Fault)


def test_the_bridges_traffic_warning_is_said_by_monitor_and_other_texts_are_not() -> None:
    clock = Clock()
    w = watch(clock)
    running(w, clock)
    assert w.feed(Text("AIS FERRY ONE CPA 150m in 240s")) == ["traffic: AIS FERRY ONE CPA 150m in 240s"]
    assert w.feed(Text("Field Elevation Set: 0m")) == []


def test_an_amended_mission_is_followed_keeping_what_was_reached_before_the_current_item() -> None:
    clock = Clock()
    w = watch(clock)
    running(w, clock)
    w.feed(Position(10.0, *WP1))
    w.feed(Reached(1))
    w.feed(Current(2, MissionState.ACTIVE))
    wp3 = (21.845, 112.68)
    w.amended(Legs({1: WP1, 2: wp3, 3: WP2}, {1: HOME, 2: WP1, 3: wp3}, {}, 2.0))  # a task point at item 2
    assert w.waypoints == 3 and w.state.reached == {1}
    for k, (t, p) in enumerate([(20.0, wp3), (30.0, WP2)], start=2):
        w.feed(Position(t, *p))
        w.feed(Reached(k))
    w.feed(Current(3, MissionState.COMPLETE))
    assert w.state.completed and w.state.reached == {1, 2, 3}
