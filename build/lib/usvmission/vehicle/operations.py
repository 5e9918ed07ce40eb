"""
Starting and watching a mission on a connected vehicle (ArduPilot Rover modes).

``start_mission``: set AUTO, arm (retrying until the vehicle is ready, within a
deadline), start. ``monitor_mission``: follow MISSION_CURRENT,
MISSION_ITEM_REACHED and the position until the mission completes; a timeout,
a disarm or a mode change away from AUTO ends it with an error.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from usvmission.errors import MonitorError, VehicleRefused
from usvmission.mission.mavenums import MavCmd, MavResult, MissionState, RoverMode
from usvmission.vehicle.link import MavlinkLink

MAV_MODE_FLAG_SAFETY_ARMED = 128
Progress = Callable[[int, int], None]


def start_mission(link: MavlinkLink, ready_timeout_s: float = 30.0) -> list[str]:
    """
    Put the vehicle in AUTO, arm it and start the mission.

    Raises
    ------
    VehicleRefused
        AUTO, arming or start refused (with the vehicle's STATUSTEXT), or not ready in time.
    """
    texts: list[str] = []
    result, said = link.command(MavCmd.DO_SET_MODE, 1, float(RoverMode.AUTO))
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
    return texts


@dataclass
class MonitorResult:
    """What the mission did."""

    reached: list[int] = field(default_factory=list)
    track: list[tuple[float, float, float]] = field(default_factory=list)
    texts: list[str] = field(default_factory=list)
    completed: bool = False
    wall_s: float = 0.0
    last_sim_time_s: float = 0.0


def monitor_mission(
    link: MavlinkLink,
    timeout_s: float = 600.0,
    until_complete: bool = True,
    progress: Progress | None = None,
) -> MonitorResult:
    """
    Watch the mission until it completes (or, without ``until_complete``, until the timeout).

    Raises
    ------
    MonitorError
        Timeout before completion, disarm, or a mode change away from AUTO.
    """
    out = MonitorResult()
    t0 = time.monotonic()
    end = t0 + timeout_s
    total = 0
    was_armed = False
    types = {"MISSION_CURRENT", "MISSION_ITEM_REACHED", "GLOBAL_POSITION_INT", "HEARTBEAT", "STATUSTEXT"}
    while time.monotonic() < end:
        msg = link.recv(types, min(1.0, max(0.0, end - time.monotonic())))
        if msg is None:
            continue
        kind = msg.get_type()
        if kind == "GLOBAL_POSITION_INT":
            out.last_sim_time_s = msg.time_boot_ms / 1000.0
            out.track.append((out.last_sim_time_s, msg.lat / 1e7, msg.lon / 1e7))
        elif kind == "MISSION_ITEM_REACHED":
            if msg.seq not in out.reached:
                out.reached.append(int(msg.seq))
                if progress and total:
                    progress(min(int(msg.seq), total), total)
        elif kind == "MISSION_CURRENT":
            total = int(getattr(msg, "total", 0)) or total
            if getattr(msg, "mission_state", 0) == MissionState.COMPLETE:
                out.completed = True
        elif kind == "STATUSTEXT":
            text = str(msg.text).rstrip("\x00")
            out.texts.append(text)
            if text.startswith("Mission Complete"):
                out.completed = True
        elif kind == "HEARTBEAT" and msg.get_srcComponent() == link.target.component:
            armed = bool(msg.base_mode & MAV_MODE_FLAG_SAFETY_ARMED)
            if was_armed and not armed and not out.completed:
                raise MonitorError(f"vehicle disarmed after reaching {len(out.reached)} items")
            was_armed = was_armed or armed
            if msg.custom_mode != RoverMode.AUTO and not out.completed and was_armed:
                try:
                    mode = RoverMode(msg.custom_mode).name
                except ValueError:
                    mode = str(msg.custom_mode)
                raise MonitorError(f"vehicle left AUTO (now {mode}) after reaching {len(out.reached)} items")
        if out.completed and until_complete:
            out.wall_s = time.monotonic() - t0
            return out
    out.wall_s = time.monotonic() - t0
    if until_complete:
        raise MonitorError(f"mission not complete after {timeout_s:g} s ({len(out.reached)} items reached)")
    return out
