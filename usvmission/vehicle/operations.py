"""
Starting and watching a mission on a connected vehicle (ArduPilot Rover modes).

``start_mission`` makes the vehicle fly the uploaded mission from item 1 whatever state it is in: after a
completed mission ArduPilot holds in AUTO with MISSION_CURRENT at the old last item, state COMPLETE, and
setting AUTO and arming again leaves it there (``mavlink-facts.md`` 7.1). So: wait until ready, leave AUTO,
set the current item to 1, enter AUTO (before arming, so a refusal leaves the vehicle disarmed), arm,
MISSION_START, and confirm the mission is running.

Before any of that, ``check_start`` reads the mission back and the boat's position: no mission, another mission
than the one given, or a boat farther from the first waypoint than WP_RADIUS plus a margin (unless a chart says
the straight leg there is safe) is refused, because the vehicle would sail straight there.

``monitor_mission`` follows MISSION_CURRENT, MISSION_ITEM_REACHED and the position, and counts the mission's own
waypoints. A COMPLETE state counts only after the mission was seen running in this session (a stale COMPLETE is
not the new mission's end). It has no wall-clock deadline when waiting for completion: a mission that stops
coming nearer its next waypoint, a leg far slower than its length and speed allow, a grounding, a disarm, a mode
change away from AUTO, a reboot or a silent vehicle end it with an error.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from usvmission.errors import LinkTimeout, MonitorError, StartRefused, VehicleRefused
from usvmission.mission.geometry import sailed_points
from usvmission.mission.items import Mission
from usvmission.mission.mavenums import (
    NOT_READY_STATES,
    MavCmd,
    MavMsgId,
    MavResult,
    MissionState,
    MissionType,
    RoverMode,
)
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.protocol import TransferParams, download
from usvmission.vehicle.transfer import mission_from_download
from usvmission.vehicle.verify import compare

MAV_MODE_FLAG_SAFETY_ARMED = 128
Progress = Callable[[int, int], None]
#: A position check: (lat, lon) -> a warning, or None when all is well.
Watch = Callable[[float, float], str | None]
#: A straight-leg check: ((lat, lon) from, (lat, lon) to) -> why it is unsafe, or None.
LegCheck = Callable[[tuple[float, float], tuple[float, float]], str | None]
GLOBAL_POSITION_INT_ID = MavMsgId.GLOBAL_POSITION_INT
#: Least wall time before a mission counts as not started: at a high SITL speed-up (2000x) the vehicle's states
#: arrive about every 200 of its seconds, so its clock alone would call a running mission not started.
NOT_STARTED_WALL_S = 3.0
_LOITER = re.compile(r"Loiter for (\d+) seconds")
_AGROUND = re.compile(r"aground", re.IGNORECASE)


def _mission_current(link: MavlinkLink, timeout_s: float) -> tuple[int, int] | None:
    """The next MISSION_CURRENT: (seq, mission_state), or None."""
    msg = link.recv({"MISSION_CURRENT"}, timeout_s)
    if msg is None:
        return None
    return int(msg.seq), int(getattr(msg, "mission_state", 0))


@dataclass(frozen=True)
class StartCheck:
    """
    What ``start_mission`` checks before it sends the boat anywhere.

    Parameters
    ----------
    margin_m
        Distance beyond the vehicle's WP_RADIUS within which the boat counts as at the mission's start.
    leg_check
        Judges the straight leg from the boat to the first waypoint, ``(from, to) -> reason it is unsafe`` or
        None when safe (built from a chart); without one, a boat away from the start is refused.
    expected
        The mission the vehicle must hold (compared item by item with what it reads back).
    """

    margin_m: float = 25.0
    leg_check: LegCheck | None = None
    expected: Mission | None = None


def vehicle_position(link: MavlinkLink, timeout_s: float = 5.0) -> tuple[float, float] | None:
    """
    The vehicle's (lat, lon) from GLOBAL_POSITION_INT, or None when it reports none within ``timeout_s``.

    A booting ArduPilot reports 0, 0 until its EKF has a GPS fix; GLOBAL_POSITION_INT is asked for (REQUEST_MESSAGE)
    every second where it is not streamed.
    """
    end = time.monotonic() + timeout_s
    v = link.target
    while time.monotonic() < end:
        msg = link.recv({"GLOBAL_POSITION_INT"}, min(1.0, max(0.0, end - time.monotonic())))
        if msg is None:
            link.send("command_long_send", v.system, v.component, int(MavCmd.REQUEST_MESSAGE), 0,
                      float(GLOBAL_POSITION_INT_ID), 0, 0, 0, 0, 0, 0)
            continue
        if msg.lat != 0 or msg.lon != 0:
            return msg.lat / 1e7, msg.lon / 1e7
    return None


def stored_mission(link: MavlinkLink, params: TransferParams = TransferParams()) -> Mission:
    """The mission the vehicle holds (item 0 its home)."""
    items = download(link.port(), MissionType.MISSION, params)
    return mission_from_download(items, (), ())


def check_start(link: MavlinkLink, check: StartCheck, params: TransferParams = TransferParams(),
                position_timeout_s: float = 30.0) -> str:
    """
    Refuse to start a mission the vehicle does not hold, or from a place it cannot safely sail from.

    Returns a line saying where the boat is relative to the first waypoint.

    Raises
    ------
    StartRefused
        No mission, another mission than ``check.expected``, no position, or the boat away from the start
        with no chart saying the straight leg there is safe.
    """
    held = stored_mission(link, params)
    points, legs, _ = sailed_points(held)
    if len(held.items) <= 1 or len(points) < 2:
        raise StartRefused("the vehicle holds no mission: upload one first (usvmission upload --connect URL FILE)")
    if check.expected is not None:
        diffs = compare(check.expected.items, held.items, MissionType.MISSION,
                        home_at_zero=check.expected.dialect == "ardupilot")
        if diffs:
            raise StartRefused(f"the vehicle holds a different mission than the one given ({diffs[0]}): "
                               "upload it first")
    first, seq = (points[1], legs[0]) if len(points) > len(legs) else (points[0], legs[0])
    boat = vehicle_position(link, position_timeout_s)
    if boat is None:
        raise StartRefused(f"the vehicle reports no position after {position_timeout_s:g} s (no GPS fix?): wait for a "
                           "fix and start again")
    try:
        radius = link.get_param("WP_RADIUS")
    except LinkTimeout:
        radius = 2.0
    allowed = radius + check.margin_m
    to_first = _distance_m(boat, first)
    if check.expected is not None:  # the plan's own start: from there the first leg is the planned one
        from_start = _distance_m(boat, (check.expected.home_lat_deg, check.expected.home_lon_deg))
        if from_start <= allowed:
            return f"the boat is {from_start:.0f} m from the mission's start"
        where = (f"the boat is {from_start:.0f} m from the mission's start and {to_first:.0f} m from its first "
                 f"waypoint (item {seq})")
    else:
        where = f"the boat is {to_first:.0f} m from the mission's first waypoint (item {seq})"
    if to_first <= allowed:
        return f"the boat is {to_first:.0f} m from the mission's first waypoint (item {seq})"
    if check.leg_check is None:
        known = "" if check.expected is not None else " (give --plan FILE to start from the plan's own start)"
        raise StartRefused(
            f"{where}, more than WP_RADIUS {radius:g} m + {check.margin_m:g} m{known}: the vehicle would sail "
            "straight to that waypoint; plan the mission from where the boat is (usvmission plan SPEC "
            "--from-vehicle URL) and upload it, or give --chart CHART to check that straight leg")
    unsafe = check.leg_check(boat, first)
    if unsafe:
        raise StartRefused(f"{where} and the straight leg there is not safe: {unsafe}; plan the mission from "
                           "where the boat is (usvmission plan SPEC --from-vehicle URL) and upload it")
    return f"{where}; the straight leg there is safe by the chart"


def start_mission(link: MavlinkLink, ready_timeout_s: float = 30.0, confirm_timeout_s: float = 10.0,
                  check: StartCheck | None = StartCheck()) -> list[str]:
    """
    Make the vehicle fly its mission from item 1: ready, checks, HOLD, current item 1, AUTO, arm, MISSION_START.

    Returns the vehicle's STATUSTEXT seen meanwhile (the start check's line first, when made).

    Raises
    ------
    StartRefused
        The start check refused (``check``; None skips it).
    VehicleRefused
        A step refused (with the vehicle's STATUSTEXT), not ready in time, or the mission did not start.
    """
    texts: list[str] = []
    link.wait_ready(ready_timeout_s)
    if check is not None:
        texts.append(check_start(link, check, position_timeout_s=ready_timeout_s))
    if link.state.custom_mode == RoverMode.AUTO:  # re-entering AUTO is what restarts a finished mission
        result, said = link.command(MavCmd.DO_SET_MODE, 1, float(RoverMode.HOLD))
        texts += said
        if result != MavResult.ACCEPTED:
            raise VehicleRefused("HOLD mode (to restart the mission)", result.name, texts)
    result, said = link.command(MavCmd.DO_SET_MISSION_CURRENT, 1)
    texts += said
    if result != MavResult.ACCEPTED:  # older firmware: the deprecated MISSION_SET_CURRENT message
        v = link.target
        link.send("mission_set_current_send", v.system, v.component, 1)
    result, said = link.command(MavCmd.DO_SET_MODE, 1, float(RoverMode.AUTO))  # before arming: a refusal leaves it disarmed
    texts += said
    if result != MavResult.ACCEPTED:
        raise VehicleRefused("AUTO mode", result.name, texts)
    end = time.monotonic() + ready_timeout_s
    while True:
        result, said = link.command(MavCmd.COMPONENT_ARM_DISARM, 1)
        texts += said
        if result == MavResult.ACCEPTED:
            break
        if time.monotonic() > end:
            raise VehicleRefused("arming", result.name, texts)
        time.sleep(1.0)
    result, said = link.command(MavCmd.MISSION_START, 0, 0)
    texts += said
    if result != MavResult.ACCEPTED:
        raise VehicleRefused("MISSION_START", result.name, texts)
    end = time.monotonic() + confirm_timeout_s
    last: tuple[int, int] | None = None
    while time.monotonic() < end:
        last = _mission_current(link, max(0.0, end - time.monotonic())) or last
        if last and last[0] >= 1 and last[1] in (MissionState.ACTIVE, MissionState.UNKNOWN):
            return texts
    state = f"item {last[0]}, {MissionState(last[1]).name}" if last else "no MISSION_CURRENT"
    raise VehicleRefused("MISSION_START", f"the mission did not start ({state})", texts)


@dataclass
class MonitorResult:
    """What the mission did after it was started."""

    reached: list[int] = field(default_factory=list)
    track: list[tuple[float, float, float]] = field(default_factory=list)
    texts: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    completed: bool = False
    wall_s: float = 0.0
    last_sim_time_s: float = 0.0
    waypoints: int = 0


@dataclass(frozen=True)
class _Legs:
    """The mission's positional items as the monitor follows them."""

    targets: dict[int, tuple[float, float]]  # seq -> (lat, lon)
    starts: dict[int, tuple[float, float]]  # seq -> where its leg starts
    holds_s: dict[int, float]
    speed_mps: float

    @classmethod
    def of(cls, mission: Mission, speed_mps: float) -> _Legs:
        points, legs, _ = sailed_points(mission)
        if len(points) > len(legs):  # home starts the path
            starts = dict(zip(legs, points[:-1]))
            targets = dict(zip(legs, points[1:]))
        else:
            targets = dict(zip(legs, points))
            starts = dict(zip(legs, [points[0], *points[:-1]]))
        holds = {it.seq: float(it.param1) for it in mission.items if it.command == MavCmd.NAV_WAYPOINT and it.seq in targets}
        for it in mission.items:
            if it.command == MavCmd.DO_CHANGE_SPEED and it.param2 > 0:
                speed_mps = float(it.param2)
                break
        return cls(targets, starts, holds, max(0.1, speed_mps))

    def expected_s(self, seq: int) -> float:
        """Time the leg ending at ``seq`` needs at the mission speed, with its hold."""
        if seq not in self.targets:
            return 0.0
        return _distance_m(self.starts[seq], self.targets[seq]) / self.speed_mps + self.holds_s.get(seq, 0.0)


def monitor_mission(
    link: MavlinkLink,
    timeout_s: float = 600.0,
    until_complete: bool = True,
    progress: Progress | None = None,
    stall_s: float = 60.0,
    watch: Watch | None = None,
    warn: Callable[[str], None] | None = None,
    mission: Mission | None = None,
    depth_at: Callable[[float, float], str] | None = None,
    silent_s: float = 15.0,
    leg_factor: float = 3.0,
) -> MonitorResult:
    """
    Watch the mission until it completes (or, without ``until_complete``, for ``timeout_s`` wall seconds).

    With ``until_complete`` there is no wall-clock deadline: a mission may last hours. It fails only when the
    vehicle stops progressing, grounds, disarms, leaves AUTO, reboots or goes silent.

    Parameters
    ----------
    stall_s
        Vehicle seconds (its GLOBAL_POSITION_INT clock) without a new item and without coming 2 m nearer the
        current waypoint after which the mission counts as not progressing (a hold extends it).
    mission
        The mission the vehicle flies (default: read back from it); its waypoints are what is counted.
    depth_at
        The charted depth at a position in words, for a grounding report.
    silent_s
        Wall seconds without any message from the vehicle after which it counts as gone.
    leg_factor
        A leg taking more than this times its length over the mission speed (plus ``stall_s`` and its hold)
        counts as not progressing, even while the boat moves.

    Raises
    ------
    MonitorError
        Not progressing, aground (with where and the charted depth), disarmed, out of AUTO, rebooted or silent.
    """
    held = mission if mission is not None else stored_mission(link)
    try:
        wp_speed = link.get_param("WP_SPEED")
    except LinkTimeout:
        wp_speed = 1.0
    legs = _Legs.of(held, wp_speed)
    if not legs.targets:
        raise MonitorError("the vehicle holds no mission to monitor: upload one and start it (usvmission start)")
    out = MonitorResult(waypoints=len(legs.targets))
    _drain(link)
    t0 = time.monotonic()
    end = t0 + timeout_s if not until_complete else math.inf
    reached: set[int] = set()
    was_armed = seen_auto = seen_running = False
    stale_complete_seq: int | None = None
    seq = -1
    last_t = -1.0
    best_d = math.inf
    samples = 0  # positions since the last progress
    progress_t = -1.0  # vehicle time of the last progress
    leg_t = first_t = -1.0  # vehicle time the current leg began, and of the first position
    confirm_t = -1.0  # vehicle time the vehicle last said (MISSION_CURRENT) it is still on the current item
    allowance = stall_s
    warned: str | None = None
    heard = time.monotonic()
    pos: tuple[float, float] | None = None
    types = {"MISSION_CURRENT", "MISSION_ITEM_REACHED", "GLOBAL_POSITION_INT", "HEARTBEAT", "STATUSTEXT"}

    def fail(what: str) -> MonitorError:
        return MonitorError(f"{what} after reaching {len(reached)} of {out.waypoints} waypoints")

    def mark(done: set[int]) -> None:
        new = {k for k in done if k in legs.targets} - reached
        if new:
            reached.update(new)
            out.reached = sorted(reached)
            if progress:
                progress(len(reached), out.waypoints)

    while time.monotonic() < end:
        msg = link.recv(types, min(1.0, max(0.0, end - time.monotonic())))
        now = time.monotonic()
        if msg is None:
            if now - heard > silent_s:
                last = f"; its last message: {link.last_text()!r}" if link.last_text() else ""
                raise fail(f"nothing heard from the vehicle for {now - heard:.0f} s (it rebooted, crashed or the "
                           f"link dropped){last}")
            continue
        heard = now
        kind = msg.get_type()
        if kind == "GLOBAL_POSITION_INT":
            t, lat, lon = msg.time_boot_ms / 1000.0, msg.lat / 1e7, msg.lon / 1e7
            if last_t >= 0 and t < last_t - 1.0:
                raise fail(f"the vehicle rebooted (its clock went back from {last_t:.0f} s to {t:.0f} s)")
            last_t = out.last_sim_time_s = t
            pos = (lat, lon)
            out.track.append((t, lat, lon))
            if progress_t < 0:
                progress_t = first_t = t
            if leg_t < 0 and seen_running:
                leg_t = t  # the leg's clock starts at the first position after it began
            if (not seen_running and stale_complete_seq is None and t - first_t > stall_s and samples >= 3
                    and time.monotonic() - t0 > NOT_STARTED_WALL_S):  # a sped-up SITL: states come ~1/10 s apart
                raise MonitorError(f"the mission has not started after {t - first_t:.0f} s of vehicle time "
                                   "(run `usvmission start`)")
            target = legs.targets.get(seq)
            d = _distance_m(pos, target) if target else 0.0
            samples += 1
            if target is None:
                if seen_running:
                    progress_t, samples = t, 0  # at a DO_ item: nothing to approach
            elif d < best_d - 2.0:
                best_d, progress_t, samples = d, t, 0
            running = seen_running or stale_complete_seq is not None
            # judged only once the vehicle itself has said, since, that it is still on this item: on a lossy link
            # a lost MISSION_CURRENT would otherwise leave us timing a leg it has already finished
            if running and confirm_t - progress_t > allowance and samples >= 3:  # sparse reports: judge on several
                if stale_complete_seq is not None and not seen_running:
                    raise MonitorError(f"the mission is not progressing: the vehicle still reports its previous mission "
                                       f"complete at item {stale_complete_seq} (run `usvmission start` to fly the new one)")
                raise fail(f"the mission is not progressing: {t - progress_t:.0f} s without coming nearer item {seq} "
                           f"({d:.0f} m away)")
            need = legs.expected_s(seq)
            if seen_running and leg_t >= 0 and need > 0 and confirm_t - leg_t > leg_factor * need + stall_s:
                raise fail(f"the mission is not progressing: the leg to item {seq} has taken {confirm_t - leg_t:.0f} s, "
                           f"more than {leg_factor:g} x the {need:.0f} s it needs at {legs.speed_mps:g} m/s")
            if watch is not None:
                note = watch(lat, lon)
                if note and note != warned:
                    out.warnings.append(note)
                    if warn:
                        warn(note)
                warned = note
        elif kind == "MISSION_ITEM_REACHED":
            if seen_running or stale_complete_seq is None:
                seen_running = True
                mark({int(msg.seq)})
                progress_t = out.last_sim_time_s
                if int(msg.seq) >= seq:  # done with it, whether or not its MISSION_CURRENT reaches us
                    seq = int(msg.seq) + 1
                    leg_t, samples, best_d = -1.0, 0, math.inf
                    allowance = stall_s + legs.holds_s.get(seq, 0.0)
        elif kind == "MISSION_CURRENT":
            state = int(getattr(msg, "mission_state", 0))
            new_seq = int(msg.seq)
            if state == MissionState.ACTIVE:
                seen_running = True
                stale_complete_seq = None
            if new_seq == seq:
                confirm_t = out.last_sim_time_s
            if new_seq != seq:
                confirm_t = out.last_sim_time_s
                if seen_running and seq >= 1 and new_seq > seq:
                    mark(set(range(seq, new_seq)))  # the items passed on the way
                seq = new_seq
                progress_t, leg_t, samples = out.last_sim_time_s, -1.0, 0
                best_d = math.inf
                allowance = stall_s + legs.holds_s.get(seq, 0.0)
            if state == MissionState.COMPLETE:
                if seen_running:
                    mark(set(legs.targets))
                    out.completed = True
                elif stale_complete_seq is None:
                    stale_complete_seq = seq
        elif kind == "STATUSTEXT":
            text = str(msg.text).rstrip("\x00")
            out.texts.append(text)
            if _AGROUND.search(text):
                lat, lon = _latlon_in(text) or pos or (math.nan, math.nan)
                depth = f", {depth_at(lat, lon)}" if depth_at is not None and lat == lat else ""
                raise fail(f"vehicle aground at {lat:.6f}, {lon:.6f}{depth} ({text})")
            if (m := _LOITER.search(text)) is not None:
                allowance = stall_s + float(m.group(1))
            if text.startswith("Mission Complete") and seen_running:
                mark(set(legs.targets))
                out.completed = True
        elif kind == "HEARTBEAT" and msg.get_srcComponent() == link.target.component:
            if seen_running and int(msg.system_status) in NOT_READY_STATES:
                raise fail("the vehicle rebooted (its heartbeat says it is starting up)")
            armed = bool(msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)
            if was_armed and not armed and not out.completed:
                raise fail("vehicle disarmed")
            was_armed = was_armed or armed
            seen_auto = seen_auto or (armed and msg.custom_mode == RoverMode.AUTO)
            if msg.custom_mode != RoverMode.AUTO and not out.completed and seen_auto:
                try:
                    mode = RoverMode(msg.custom_mode).name
                except ValueError:
                    mode = str(msg.custom_mode)
                raise fail(f"vehicle left AUTO (now {mode})")
        if out.completed and until_complete:
            out.wall_s = time.monotonic() - t0
            return out
    out.wall_s = time.monotonic() - t0
    return out


def _drain(link: MavlinkLink, max_s: float = 1.0) -> None:
    """Read what the link has buffered (positions and states from before now), so the watch starts fresh."""
    end = time.monotonic() + max_s
    while time.monotonic() < end and link.recv(None, 0.005) is not None:
        pass


_LATLON = re.compile(r"(-?\d+\.\d+)\s*,\s*(-?\d+\.\d+)")


def _latlon_in(text: str) -> tuple[float, float] | None:
    """A "LAT, LON" pair in a STATUSTEXT."""
    m = _LATLON.search(text)
    return (float(m.group(1)), float(m.group(2))) if m else None


def _distance_m(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Small-distance approximation between two (lat, lon) points."""
    dlat = math.radians(b[0] - a[0])
    dlon = math.radians(b[1] - a[1]) * math.cos(math.radians((a[0] + b[0]) / 2))
    return 6_371_000.0 * math.hypot(dlat, dlon)
