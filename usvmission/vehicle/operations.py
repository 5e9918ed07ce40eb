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

``start_mission`` first waits until the vehicle says it could arm (SYS_STATUS's pre-arm bit, else a 3D fix), quotes
its own "PreArm: ..." reason when it will not, and on any failure puts its mode back and disarms it if it armed it.

``monitor_mission`` reads the link and feeds what the vehicle says to the watch's state machine
(:mod:`usvmission.vehicle.watch`: the rules, each fault a named transition); a connection that breaks (a TCP
vehicle rebooting) is opened again and the watch goes on. It has no wall-clock deadline when waiting for
completion: a mission that stops coming nearer its next waypoint (or is held at its fence), a leg far slower than
its length and speed allow, a grounding, a disarm, a mode change away from AUTO, a reboot it cannot recover from
or a silent vehicle end it with an error. The track is handed out as it grows, so a caller can keep it.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from usvmission.errors import (
    LinkError,
    LinkLost,
    LinkTimeout,
    MissionRejected,
    MonitorError,
    StartRefused,
    VehicleRefused,
)
from usvmission.mission.fence_area import fence_test
from usvmission.mission.geometry import sailed_points
from usvmission.mission.items import Mission
from usvmission.mission.mavenums import (
    GPS_FIX_3D,
    MAV_SYS_STATUS_PREARM_CHECK,
    NOT_READY_STATES,
    MavCmd,
    MavMsgId,
    MavResult,
    MissionState,
    MissionType,
    RoverMode,
)
from usvmission.mission.resume import mission_digest
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.protocol import TransferParams, download
from usvmission.vehicle.transfer import mission_from_download
from usvmission.vehicle.verify import compare
from usvmission.vehicle.watch import (
    Back,
    Current,
    Event,
    Fault,
    FenceTest,
    Heartbeat,
    Legs,
    Lost,
    MissionWatch,
    Position,
    Quiet,
    Reached,
    Text,
    WatchParams,
    distance_m,
    verdict,
)

MAV_MODE_FLAG_SAFETY_ARMED = 128
#: What Rover says to every link when its mission changed in AUTO (measured on the 4.6.2 SITL; "Flight plan
#: received" goes only to the uploader's link, the monitor's own after its own upload). The monitor then reads the
#: mission again.
NEW_MISSION_TEXTS = ("Auto mission changed",)
#: Wall seconds after that text before the mission is read again (the uploader reads it back first).
RELOAD_AFTER_S = 2.0
Progress = Callable[[int, int], None]
#: A position check: (lat, lon) -> a warning, or None when all is well.
Watch = Callable[[float, float], str | None]
#: A straight-leg check: ((lat, lon) from, (lat, lon) to) -> why it is unsafe, or None.
LegCheck = Callable[[tuple[float, float], tuple[float, float]], str | None]
GLOBAL_POSITION_INT_ID = MavMsgId.GLOBAL_POSITION_INT


def mission_current(link: MavlinkLink, timeout_s: float) -> tuple[int, int] | None:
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
    to_first = distance_m(boat, first)
    if check.expected is not None:  # the plan's own start: from there the first leg is the planned one
        from_start = distance_m(boat, (check.expected.home_lat_deg, check.expected.home_lon_deg))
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


#: STATUSTEXT prefixes that give the vehicle's reason for refusing to arm (ArduPilot AP_Arming).
_ARM_REASON = ("PreArm:", "Arm:")


def arming_reason(texts: list[str]) -> str:
    """The vehicle's own reason for refusing to arm among its STATUSTEXT ("" without one), the latest first."""
    for text in reversed(texts):
        if text.startswith(_ARM_REASON):
            return text
    return ""


def wait_armable(link: MavlinkLink, timeout_s: float, progress: Callable[[str], None] | None = None) -> list[str]:
    """
    Wait until the vehicle says it could arm: its heartbeat out of BOOT/CALIBRATING, then SYS_STATUS's pre-arm
    bit healthy (ArduPilot's own checks: EKF, GPS, fence, ...) where it reports one, else a 3D GPS fix. Returns the
    STATUSTEXT seen meanwhile. A vehicle that sends no SYS_STATUS within 3 s is taken as ready once its heartbeat is.

    Raises
    ------
    VehicleRefused
        Not ready within ``timeout_s``, with the vehicle's own pre-arm reason where it gave one.
    """
    end = time.monotonic() + timeout_s
    texts: list[str] = []
    try:
        link.wait_ready(timeout_s)
    except LinkTimeout:
        raise VehicleRefused("arming", f"not ready after {timeout_s:g} s (its heartbeat still says "
                                       f"{link.state.status.name})", texts) from None
    first = time.monotonic()
    judged_by = ""  # "prearm" (SYS_STATUS's pre-arm bit), "gps" (GPS_RAW_INT's fix), or "" (nothing reported yet)
    said = ""
    while time.monotonic() < end:
        msg = link.recv({"SYS_STATUS", "GPS_RAW_INT", "STATUSTEXT"}, min(1.0, max(0.0, end - time.monotonic())))
        if not judged_by and time.monotonic() - first > 3.0:
            return texts  # neither reported (STATUSTEXT chatter may keep coming): ready by its heartbeat
        if msg is None:
            continue
        kind = msg.get_type()
        if kind == "STATUSTEXT":
            texts.append(str(msg.text).rstrip("\x00"))
            reason = arming_reason(texts[-1:])
            if reason and reason != said and progress:
                progress(f"waiting for the vehicle: {reason}")
            said = reason or said
        elif kind == "SYS_STATUS" and msg.onboard_control_sensors_present & MAV_SYS_STATUS_PREARM_CHECK:
            judged_by = "prearm"
            if msg.onboard_control_sensors_health & MAV_SYS_STATUS_PREARM_CHECK:
                return texts
        elif kind == "GPS_RAW_INT" and judged_by != "prearm":
            judged_by = "gps"
            if int(msg.fix_type) >= GPS_FIX_3D:
                return texts
    if not judged_by:
        return texts  # it reports neither: its arming answer will tell
    reason = arming_reason(texts) or "no pre-arm reason given"
    raise VehicleRefused("arming", f"not ready to arm after {timeout_s:g} s", [reason])


def start_mission(link: MavlinkLink, ready_timeout_s: float = 120.0, confirm_timeout_s: float = 10.0,
                  check: StartCheck | None = StartCheck(),
                  progress: Callable[[str], None] | None = None) -> list[str]:
    """
    Make the vehicle fly its mission from item 1: ready, checks, HOLD, current item 1, AUTO, arm, MISSION_START.

    Returns the vehicle's STATUSTEXT seen meanwhile (the start check's line first, when made). On any failure the
    vehicle is left as it was found: its mode set back, and disarmed again if this call armed it.

    Raises
    ------
    StartRefused
        The start check refused (``check``; None skips it).
    VehicleRefused
        A step refused (with the vehicle's own reason: its "PreArm: ..." or "Arm: ..." text where it gave one),
        not ready in time, or the mission did not start.
    """
    texts: list[str] = []
    link.check_alone()  # never judge, or arm, a vehicle that may not be the one meant
    link.wait_ready(ready_timeout_s)
    if check is not None:
        texts.append(check_start(link, check, position_timeout_s=ready_timeout_s))
    texts += wait_armable(link, ready_timeout_s, progress)
    link.check_alone()
    found_mode = link.state.custom_mode
    found_armed = bool(link.state.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)
    armed_here = False
    try:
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
        end = time.monotonic() + min(ready_timeout_s, 30.0)
        while True:
            result, said = link.command(MavCmd.COMPONENT_ARM_DISARM, 1)
            texts += said
            if result == MavResult.ACCEPTED:
                armed_here = not found_armed
                break
            if time.monotonic() > end:
                reason = arming_reason(texts)
                raise VehicleRefused("arming", result.name, [reason] if reason else texts)
            time.sleep(1.0)
        result, said = link.command(MavCmd.MISSION_START, 0, 0)
        texts += said
        if result != MavResult.ACCEPTED:
            raise VehicleRefused("MISSION_START", result.name, texts)
        end = time.monotonic() + confirm_timeout_s
        last: tuple[int, int] | None = None
        while time.monotonic() < end:
            last = mission_current(link, max(0.0, end - time.monotonic())) or last
            if last and last[0] >= 1 and last[1] in (MissionState.ACTIVE, MissionState.UNKNOWN):
                return texts
        state = f"item {last[0]}, {MissionState(last[1]).name}" if last else "no MISSION_CURRENT"
        raise VehicleRefused("MISSION_START", f"the mission did not start ({state})", texts)
    except (VehicleRefused, LinkTimeout):
        _leave_as_found(link, found_mode, armed_here)
        raise


def _leave_as_found(link: MavlinkLink, mode: int, disarm: bool) -> None:
    """Put the vehicle back as ``start`` found it (best effort: the link may be what failed)."""
    try:
        if disarm:
            link.command(MavCmd.COMPONENT_ARM_DISARM, 0, retries=2)
        if link.state.custom_mode != mode:
            link.command(MavCmd.DO_SET_MODE, 1, float(mode), retries=2)
    except LinkError:
        pass


@dataclass
class MonitorResult:
    """What the mission did after it was started."""

    reached: list[int] = field(default_factory=list)
    track: list[tuple[float, float, float]] = field(default_factory=list)
    texts: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    completed: bool = False
    wall_s: float = 0.0
    last_sim_time_s: float = 0.0
    mission_s: float = 0.0
    waypoints: int = 0


def legs_of(mission: Mission, speed_mps: float) -> Legs:
    """The mission's positional items as the watch follows them (its own DO_CHANGE_SPEED beats ``speed_mps``)."""
    points, legs, _ = sailed_points(mission)
    if not points:  # no positional item: nothing to follow
        return Legs({}, {}, {}, max(0.1, speed_mps))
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
    return Legs(targets, starts, holds, max(0.1, speed_mps))


def vehicle_fence(link: MavlinkLink, params: TransferParams = TransferParams()) -> FenceTest | None:
    """The fence the vehicle holds, as a test of where it lets the boat go (None without one or when unreadable)."""
    try:
        items = download(link.port(), MissionType.FENCE, params)
    except (LinkTimeout, MissionRejected):  # unreadable: the watch goes on without naming fence stops
        return None
    return fence_test(items)


def event_of(msg: Any, component: int) -> Event | None:
    """A watch event from a pymavlink message of the vehicle (None for what the watch does not follow)."""
    kind = msg.get_type()
    if kind == "GLOBAL_POSITION_INT":
        return Position(msg.time_boot_ms / 1000.0, msg.lat / 1e7, msg.lon / 1e7, math.hypot(msg.vx, msg.vy) / 100.0)
    if kind == "MISSION_ITEM_REACHED":
        return Reached(int(msg.seq))
    if kind == "MISSION_CURRENT":
        return Current(int(msg.seq), int(getattr(msg, "mission_state", 0)))
    if kind == "STATUSTEXT":
        return Text(str(msg.text).rstrip("\x00"))
    if kind == "HEARTBEAT" and msg.get_srcComponent() == component:
        return Heartbeat(bool(msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED), int(msg.custom_mode),
                         int(msg.system_status) in NOT_READY_STATES)
    return None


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
    track: Callable[[list[tuple[float, float, float]]], None] | None = None,
    reconnect_s: float = 60.0,
    clock: Callable[[], float] = time.monotonic,
    on_event: Callable[[Event, bool], None] | None = None,
    on_mission: Callable[[Mission], None] | None = None,
) -> MonitorResult:
    """
    Watch the mission until it completes (or, without ``until_complete``, for ``timeout_s`` wall seconds).

    With ``until_complete`` there is no wall-clock deadline: a mission may last hours. The rules are
    :class:`~usvmission.vehicle.watch.MissionWatch`'s; this loop reads the link, feeds it, and on a broken
    connection (a TCP vehicle that rebooted or died) opens it again and goes on watching.

    Parameters
    ----------
    stall_s, leg_factor, silent_s
        The watch's thresholds (:class:`~usvmission.vehicle.watch.WatchParams`).
    watch
        A position check (the chart's dangers): each new warning goes to ``warn`` once.
    warn
        Where notes and warnings are said as they happen.
    mission
        The mission the vehicle flies (default: read back from it); its waypoints are what is counted.
    depth_at
        The charted depth at a position in words, for a grounding report.
    track
        Called with the track so far after each position (a :class:`~usvmission.output.track_geojson.TrackWriter`'s
        ``update``), so the record grows as the boat sails whatever ends the watch.
    reconnect_s
        How long a lost connection is re-opened for before the watch gives up.
    on_event
        Called with each event the watch took and whether the mission is under way (a
        :class:`~usvmission.vehicle.record.ProgressRecorder` keeps the progress record so).
    on_mission
        Called with the vehicle's new mission when it changed under way (``amend``, or another ground station):
        on Rover's "Auto mission changed" the mission is read again :data:`RELOAD_AFTER_S` later and, where it
        differs, followed from then on.

    Raises
    ------
    MonitorError
        Not progressing, held at the fence, aground, disarmed, out of AUTO, rebooted and unable to go on,
        silent, or the link lost for good; ``fault`` says which.
    """
    held = mission if mission is not None else stored_mission(link)
    try:
        wp_speed = link.get_param("WP_SPEED")
    except LinkTimeout:
        wp_speed = 1.0
    legs = legs_of(held, wp_speed)
    if not legs.targets:
        raise MonitorError("the vehicle holds no mission to monitor: upload one and start it (usvmission start)")
    fence = vehicle_fence(link)  # what stops the boat is the fence the vehicle holds, whatever the file says
    w = MissionWatch(legs, WatchParams(stall_s, leg_factor, silent_s), clock, fence, depth_at)
    out = MonitorResult(waypoints=w.waypoints)
    _drain(link)
    t0 = clock()
    end = t0 + timeout_s if not until_complete else math.inf
    heard = clock()
    warned: str | None = None
    others_said = False
    types = {"MISSION_CURRENT", "MISSION_ITEM_REACHED", "GLOBAL_POSITION_INT", "HEARTBEAT", "STATUSTEXT"}
    reload_at = math.inf

    def say(notes: list[str]) -> None:
        for note in notes:
            out.notes.append(note)
            if warn:
                warn(note)

    try:
        while clock() < end:
            try:
                msg = link.recv(types, min(1.0, max(0.0, end - clock())))
            except LinkLost as exc:
                reload_at = math.inf  # a vehicle that went away is read again only when it says its mission changed
                say(w.feed(Lost(exc.reason)))
                try:
                    link.reconnect(reconnect_s)
                except LinkLost as gone:
                    w.state.transitions.append(Fault.LINK_LOST.name)
                    raise verdict(Fault.LINK_LOST, f"{gone} after reaching {len(w.state.reached)} of "
                                                        f"{w.waypoints} waypoints") from None
                heard = clock()
                say(w.feed(Back()))
                continue
            now = clock()
            if now >= reload_at and w.phase == "running":
                again, changed = _reload(link, held)
                reload_at = now + RELOAD_AFTER_S if again else math.inf
                if changed is not None:
                    held = changed
                    w.amended(legs_of(held, wp_speed))
                    out.waypoints = w.waypoints
                    say([f"the vehicle's mission changed under way ({len(held.items)} items, {w.waypoints} waypoints): "
                         "following the new one"])
                    if on_mission is not None:
                        on_mission(held)
                    if progress:
                        progress(len(w.state.reached), w.waypoints)
            if msg is None:
                if now - heard > silent_s:
                    w.feed(Quiet(now - heard, link.last_text()))
                continue
            heard = now
            if link.named is None and len(link.systems) > 1 and not others_said:
                others_said = True
                ids = ", ".join(str(s) for s in sorted(link.systems))
                say([f"vehicles of system ids {ids} answer on {link.url}: following system {link.target.system} "
                     "(name the one meant with --sysid)"])
            event = event_of(msg, link.target.component)
            if event is None:
                continue
            if reload_at == math.inf and w.phase == "running" and _changed(event):  # not while it reboots
                reload_at = now + RELOAD_AFTER_S
            before = len(w.state.reached)
            say(w.feed(event))
            if on_event is not None:
                on_event(event, w.running)
            if len(w.state.reached) != before and progress:
                progress(len(w.state.reached), w.waypoints)
            if isinstance(event, Position):
                if track is not None:
                    track(w.state.track)
                if watch is not None:
                    note = watch(event.lat_deg, event.lon_deg)
                    if note and note != warned:
                        out.warnings.append(note)
                        if warn:
                            warn(note)
                    warned = note
            if w.state.completed and until_complete:
                break
    finally:
        st = w.state
        out.reached, out.track, out.texts, out.completed = sorted(st.reached), st.track, st.texts, st.completed
        out.last_sim_time_s = st.last_t_s
        out.mission_s = st.mission_s + (st.last_t_s - w.run_from_t if w.run_from_t >= 0 else 0.0)
        out.wall_s = clock() - t0
    return out


def _changed(event: Event) -> bool:
    """
    Whether ``event`` says the vehicle's mission changed under way: Rover's text of a new mission in AUTO. (Not a
    MISSION_CURRENT of another count: a rebooting vehicle sends those too, and reading its mission then cost a CI
    rehearsal a second lost link.)
    """
    return isinstance(event, Text) and event.text.startswith(NEW_MISSION_TEXTS)


def _reload(link: MavlinkLink, held: Mission) -> tuple[bool, Mission | None]:
    """Read the vehicle's mission again: (whether to try again later, the new mission or None when it is the same)."""
    try:
        new = stored_mission(link)
    except (LinkTimeout, MissionRejected, LinkLost):  # the uploader's read-back may hold the vehicle: later
        return True, None
    return False, (new if mission_digest(new) != mission_digest(held) else None)


def _drain(link: MavlinkLink, max_s: float = 1.0) -> None:
    """Read what the link has buffered (positions and states from before now), so the watch starts fresh."""
    end = time.monotonic() + max_s
    while time.monotonic() < end and link.recv(None, 0.005) is not None:
        pass


