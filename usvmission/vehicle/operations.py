"""
Starting and watching a mission on a connected vehicle (ArduPilot Rover modes).

``start_mission`` makes the vehicle fly the uploaded mission from item 1 whatever state it is in: after a
completed mission ArduPilot holds in AUTO with MISSION_CURRENT at the old last item, state COMPLETE, and
setting AUTO and arming again leaves it there (``mavlink-facts.md`` 7.1). So: wait until ready, leave AUTO,
set the current item to 1, enter AUTO (before arming, so a refusal leaves the vehicle disarmed), arm,
MISSION_START, and confirm the mission is running.

``monitor_mission`` follows MISSION_CURRENT, MISSION_ITEM_REACHED and the position. A COMPLETE state counts
only after the mission was seen running in this session (a stale COMPLETE is not the new mission's end); a
mission that does not progress, a grounding, a disarm or a mode change away from AUTO end it with an error.
"""

from __future__ import annotations

import math
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from usvmission.errors import MonitorError, VehicleRefused
from usvmission.mission.mavenums import MavCmd, MavResult, MissionState, RoverMode
from usvmission.vehicle.link import MavlinkLink

MAV_MODE_FLAG_SAFETY_ARMED = 128
Progress = Callable[[int, int], None]
#: A position check: (lat, lon) -> a warning, or None when all is well.
Watch = Callable[[float, float], str | None]
_LOITER = re.compile(r"Loiter for (\d+) seconds")
_AGROUND = re.compile(r"aground", re.IGNORECASE)


def _mission_current(link: MavlinkLink, timeout_s: float) -> tuple[int, int] | None:
    """The next MISSION_CURRENT: (seq, mission_state), or None."""
    msg = link.recv({"MISSION_CURRENT"}, timeout_s)
    if msg is None:
        return None
    return int(msg.seq), int(getattr(msg, "mission_state", 0))


def start_mission(link: MavlinkLink, ready_timeout_s: float = 30.0, confirm_timeout_s: float = 10.0) -> list[str]:
    """
    Make the vehicle fly its mission from item 1: ready, HOLD, current item 1, AUTO, arm, MISSION_START.

    Returns the vehicle's STATUSTEXT seen meanwhile.

    Raises
    ------
    VehicleRefused
        A step refused (with the vehicle's STATUSTEXT), not ready in time, or the mission did not start.
    """
    texts: list[str] = []
    link.wait_ready(ready_timeout_s)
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


def monitor_mission(
    link: MavlinkLink,
    timeout_s: float = 600.0,
    until_complete: bool = True,
    progress: Progress | None = None,
    stall_s: float = 120.0,
    watch: Watch | None = None,
    warn: Callable[[str], None] | None = None,
) -> MonitorResult:
    """
    Watch the mission until it completes (or, without ``until_complete``, until the timeout).

    Parameters
    ----------
    stall_s
        Vehicle time (from its GLOBAL_POSITION_INT clock) without a new item, a reached item or 2 m of
        movement after which the mission counts as not progressing (a charted hold extends it).
    watch
        Called with each position; a warning it returns goes to ``warn`` once per episode.

    Raises
    ------
    MonitorError
        Timeout before completion, no progress, a grounding, a disarm, or a mode change away from AUTO.
    """
    out = MonitorResult()
    t0 = time.monotonic()
    end = t0 + timeout_s
    total = 0
    was_armed = False
    seen_auto = False
    seen_running = False
    stale_complete_seq: int | None = None
    seq = -1
    last_pos: tuple[float, float] | None = None
    progress_t = -1.0  # vehicle time of the last progress
    allowance = stall_s
    warned: str | None = None
    types = {"MISSION_CURRENT", "MISSION_ITEM_REACHED", "GLOBAL_POSITION_INT", "HEARTBEAT", "STATUSTEXT"}

    def fail(what: str) -> MonitorError:
        return MonitorError(f"{what} after reaching {len(out.reached)} items")

    while time.monotonic() < end:
        msg = link.recv(types, min(1.0, max(0.0, end - time.monotonic())))
        if msg is None:
            continue
        kind = msg.get_type()
        if kind == "GLOBAL_POSITION_INT":
            t, lat, lon = msg.time_boot_ms / 1000.0, msg.lat / 1e7, msg.lon / 1e7
            out.last_sim_time_s = t
            out.track.append((t, lat, lon))
            if progress_t < 0 or t < progress_t:
                progress_t = t
            moved = last_pos is None or _distance_m(last_pos, (lat, lon)) > 2.0
            if moved:
                last_pos, progress_t = (lat, lon), t
                allowance = stall_s
            elif t - progress_t > allowance and (seen_running or stale_complete_seq is not None):
                if stale_complete_seq is not None and not seen_running:
                    raise MonitorError(f"the mission is not progressing: the vehicle still reports its previous mission "
                                       f"complete at item {stale_complete_seq} (run `usvmission start` to fly the new one)")
                raise fail(f"the mission is not progressing: no movement for {t - progress_t:.0f} s at item {seq}")
            if watch is not None:
                note = watch(lat, lon)
                if note and note != warned:
                    out.warnings.append(note)
                    if warn:
                        warn(note)
                warned = note
        elif kind == "MISSION_ITEM_REACHED":
            if msg.seq not in out.reached:
                out.reached.append(int(msg.seq))
                seen_running = True
                progress_t = out.last_sim_time_s
                if progress and total:
                    progress(min(int(msg.seq), total), total)
        elif kind == "MISSION_CURRENT":
            total = int(getattr(msg, "total", 0)) or total
            state = int(getattr(msg, "mission_state", 0))
            if int(msg.seq) != seq:
                seq = int(msg.seq)
                progress_t = out.last_sim_time_s
            if state == MissionState.ACTIVE:
                seen_running = True
                stale_complete_seq = None
            elif state == MissionState.COMPLETE:
                if seen_running:
                    out.completed = True
                elif stale_complete_seq is None:
                    stale_complete_seq = seq
        elif kind == "STATUSTEXT":
            text = str(msg.text).rstrip("\x00")
            out.texts.append(text)
            if _AGROUND.search(text):
                raise fail(f"vehicle aground: {text}")
            if (m := _LOITER.search(text)) is not None:
                allowance = stall_s + float(m.group(1))
            if text.startswith("Mission Complete") and seen_running:
                out.completed = True
        elif kind == "HEARTBEAT" and msg.get_srcComponent() == link.target.component:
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
    if until_complete:
        raise fail(f"mission not complete after {timeout_s:g} s")
    return out


def _distance_m(a: tuple[float, float], b: tuple[float, float]) -> float:
    """Small-distance approximation between two (lat, lon) points."""
    dlat = math.radians(b[0] - a[0])
    dlon = math.radians(b[1] - a[1]) * math.cos(math.radians((a[0] + b[0]) / 2))
    return 6_371_000.0 * math.hypot(dlat, dlon)
