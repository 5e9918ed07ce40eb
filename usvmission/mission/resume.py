"""
Resuming a mission that stopped: where it stopped, the sensor state there, and the mission that goes on from a
point a little before the stop so that a survey line has no gap.

Everything here works on :class:`~usvmission.mission.items.Mission` values; the link (what the vehicle holds)
and the router (the safe way back to the track) are the callers'.
"""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

from usvmission.atomic import write_text
from usvmission.errors import MissionError
from usvmission.geo import metric_frame
from usvmission.mission.items import Mission, MissionItem, renumber, waypoint
from usvmission.mission.mavenums import MavCmd, MissionType

#: The commands that switch a sensor, keyed by what they switch (param1 names the relay or servo).
SENSOR_COMMANDS = (MavCmd.DO_SET_RELAY, MavCmd.DO_SET_SERVO, MavCmd.DO_SET_CAM_TRIGG_DIST)
#: How far before the stop point the interrupted leg is rejoined, by default.
REJOIN_M = 30.0
PROGRESS_VERSION = 1


def mission_digest(mission: Mission) -> str:
    """
    A short hash of what a mission's items say, as the vehicle keeps them: to tell one mission from another.

    A waypoint counts by its place and hold only (ArduPilot keeps no other param of it: what is read back from
    the vehicle hashes as what was sent); a command by its first three params. Home (item 0) does not count.
    """
    h = hashlib.sha256()
    for it in mission.items[1 if mission.dialect == "ardupilot" else 0:]:
        params = (it.param1,) if it.command == MavCmd.NAV_WAYPOINT else (it.param1, it.param2, it.param3)
        h.update(f"{int(it.command)},{it.x},{it.y},{','.join(f'{p:.3f}' for p in params)};".encode())
    return h.hexdigest()[:16]


@dataclass(frozen=True)
class Progress:
    """
    How far a mission got, as ``monitor`` records it.

    ``plan_seq`` maps the seq of each item of the mission the vehicle flies to the seq of the same item in the
    plan (identity for the plan itself; a resumed mission's rejoin items map to -1). ``current`` is the item being
    sailed to (vehicle seq), ``reached`` the plan's waypoints reached so far (plan seqs, over every run),
    ``lat``/``lon`` the last position while the mission was under way, and ``rejoin_m_along`` (a resumed mission)
    where along the interrupted leg it rejoins the plan. ``amended_to`` names the plan that replaced this one
    under way (``amend``): its own record goes on from there.
    """

    plan_digest: str
    mission_digest: str
    plan_seq: tuple[int, ...]
    current: int
    reached: tuple[int, ...]
    lat_deg: float
    lon_deg: float
    t_s: float
    runs: int = 1
    rejoin_m_along: float = -1.0
    amended_to: str = ""
    version: int = PROGRESS_VERSION

    def current_in_plan(self) -> int:
        """The plan's seq of the item being sailed to (-1 inside a rejoin)."""
        return self.plan_seq[self.current] if 0 <= self.current < len(self.plan_seq) else -1


def progress_path(plan: str | Path | None, given: str | Path | None = None) -> Path:
    """``given``, else ``PLAN.progress.json`` beside the plan (where ``monitor --plan`` keeps it and ``resume``
    looks)."""
    if given:
        return Path(given)
    if plan is None:
        raise MissionError("a progress record needs --progress FILE or --plan FILE (kept beside the plan)")
    p = Path(plan)
    return p.with_name(p.stem + ".progress.json")


def write_progress(path: str | Path, progress: Progress) -> None:
    """
    Write the progress record atomically (a laptop that reboots mid-write keeps the previous one).

    Raises
    ------
    MissionError
        The record cannot be written there (a read-only folder, a full disk).
    """
    try:
        write_text(path, json.dumps(asdict(progress), indent=1) + "\n")
    except OSError as exc:
        raise MissionError(f"{path}: cannot write the progress record ({exc.strerror or exc}); give --progress FILE "
                           "somewhere writable") from None


def read_progress(path: str | Path) -> Progress:
    """
    Read a progress record.

    Raises
    ------
    MissionError
        No such file, or not a record ``monitor`` wrote.
    """
    p = Path(path)
    try:
        data = json.loads(p.read_text())
        return Progress(str(data["plan_digest"]), str(data["mission_digest"]), tuple(int(s) for s in data["plan_seq"]),
                        int(data["current"]), tuple(int(s) for s in data["reached"]), float(data["lat_deg"]),
                        float(data["lon_deg"]), float(data["t_s"]), int(data.get("runs", 1)),
                        float(data.get("rejoin_m_along", -1.0)), str(data.get("amended_to", "")))
    except FileNotFoundError:
        raise MissionError(f"{p}: no progress record (monitor --progress writes one as the mission goes)") from None
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise MissionError(f"{p}: not a progress record monitor wrote ({type(exc).__name__.lower()}: {exc})") from None


def _kind(it: MissionItem) -> tuple[int, float]:
    return int(it.command), it.param1 if it.command != MavCmd.DO_SET_CAM_TRIGG_DIST else 0.0


def sensors_at(items: Sequence[MissionItem], before: int) -> tuple[list[MissionItem], list[MissionItem]]:
    """
    The sensors switched on at seq ``before``, and the commands that switch them off.

    A sensor is each relay, servo or camera trigger the plan commands. Its first command in the plan is its
    line-start action (a survey begins with its first line), so it is *on* where its last command before
    ``before`` is the same as that first one; its *off* command is the other setting the plan gives it (its
    line-end action), the last such before ``before`` or else the first after.

    Returns
    -------
    on, off
        The commands that set each sensor as it was on that leg, and the ones that switch those sensors off.
    """
    first: dict[tuple[int, float], MissionItem] = {}
    last: dict[tuple[int, float], MissionItem] = {}
    for it in items:
        if it.command not in SENSOR_COMMANDS:
            continue
        first.setdefault(_kind(it), it)
        if it.seq < before:
            last[_kind(it)] = it
    on = [it for key, it in last.items() if it.same_as(first[key])]
    off = []
    for it in on:
        others = [o for o in items if o.command in SENSOR_COMMANDS and _kind(o) == _kind(it) and not o.same_as(it)]
        earlier = [o for o in others if o.seq < before]
        if earlier or others:
            off.append(earlier[-1] if earlier else others[0])
    return on, off


@dataclass(frozen=True)
class Resumed:
    """A mission that goes on from a stop, and what it means against the plan."""

    mission: Mission
    plan_seq: tuple[int, ...]
    rejoin_lat_deg: float
    rejoin_lon_deg: float
    stop_lat_deg: float
    stop_lon_deg: float
    leg_to: int
    redone_m: float
    transit: tuple[tuple[float, float], ...]
    sensor_items: tuple[MissionItem, ...] = field(default=())


def stop_on_leg(plan: Mission, leg_to: int, lat_deg: float, lon_deg: float) -> tuple[float, float, float, float]:
    """
    Where a position lies on the leg ending at item ``leg_to``: (lat, lon, metres from the leg's start, its length).
    The leg starts at the waypoint (or home) before ``leg_to``.
    """
    a, b = leg_ends(plan, leg_to)
    frame = metric_frame(a[1], a[0])
    (ax, bx, px), (ay, by, py) = frame.to_xy([a[1], b[1], lon_deg], [a[0], b[0], lat_deg])
    dx, dy = bx - ax, by - ay
    length = math.hypot(dx, dy)
    f = 0.0 if length == 0 else max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / (length * length)))
    lon, lat = frame.to_lonlat([ax + f * dx], [ay + f * dy])
    return float(lat[0]), float(lon[0]), f * length, length


def leg_ends(plan: Mission, leg_to: int) -> tuple[tuple[float, float], tuple[float, float]]:
    """(lat, lon) of the start and the end of the leg that ends at item ``leg_to``."""
    by_seq = {it.seq: it for it in plan.items}
    if leg_to not in by_seq or by_seq[leg_to].command != MavCmd.NAV_WAYPOINT:
        raise MissionError(f"item {leg_to} of the plan is not a waypoint: a mission stops on a leg to a waypoint")
    start = (plan.home_lat_deg, plan.home_lon_deg)
    for it in plan.items[1 if plan.dialect == "ardupilot" else 0:]:
        if it.seq >= leg_to:
            break
        if it.command == MavCmd.NAV_WAYPOINT:
            start = (it.lat_deg, it.lon_deg)
    end = by_seq[leg_to]
    return start, (end.lat_deg, end.lon_deg)


def along_leg(plan: Mission, leg_to: int, from_start_m: float) -> tuple[float, float]:
    """The point ``from_start_m`` along the leg ending at ``leg_to`` (clamped to the leg)."""
    a, b = leg_ends(plan, leg_to)
    frame = metric_frame(a[1], a[0])
    (ax, bx), (ay, by) = frame.to_xy([a[1], b[1]], [a[0], b[0]])
    length = math.hypot(bx - ax, by - ay)
    f = 0.0 if length == 0 else max(0.0, min(1.0, from_start_m / length))
    lon, lat = frame.to_lonlat([ax + f * (bx - ax)], [ay + f * (by - ay)])
    return float(lat[0]), float(lon[0])


def resume_mission(plan: Mission, leg_to: int, stop: tuple[float, float], boat: tuple[float, float],
                   transit: Sequence[tuple[float, float]] = (), rejoin_m: float = REJOIN_M,
                   arrived_m: float = 0.0) -> Resumed:
    """
    The rest of ``plan`` from a stop on the leg to item ``leg_to``, for a boat now at ``boat``.

    Parameters
    ----------
    plan
        The mission as planned (ArduPilot dialect: home at seq 0).
    leg_to, stop
        The item the boat was sailing to and where it was (lat, lon) when the mission stopped.
    boat
        Where the boat is now: the new mission's home.
    transit
        The way from ``boat`` to the rejoin point (lat, lon), without either end: the caller's router gives
        it; empty for a straight leg.
    rejoin_m
        The leg is rejoined this far before the stop point (not before the leg's start).
    arrived_m
        The arrived radius of the new waypoints (0: the plan's own at ``leg_to``).

    Returns
    -------
    Resumed
        The new mission: sensors off, the transit, the rejoin point, the sensor state the plan had on that leg,
        then every item of the plan from ``leg_to`` on; with each item's seq in the plan.

    Raises
    ------
    MissionError
        The plan has jumps (DO_JUMP: their targets would move), or ``leg_to`` is not one of its waypoints.
    """
    if plan.dialect != "ardupilot":
        raise MissionError("resume writes ArduPilot missions (home at item 0)")
    if any(it.command == MavCmd.DO_JUMP for it in plan.items):
        raise MissionError("the plan has DO_JUMP items: a resumed mission would move their targets")
    slat, slon, done_m, _ = stop_on_leg(plan, leg_to, *stop)
    back = max(0.0, done_m - max(0.0, rejoin_m))
    rlat, rlon = along_leg(plan, leg_to, back)
    by_seq = {it.seq: it for it in plan.items}
    radius = arrived_m or by_seq[leg_to].param2
    on, off = sensors_at(plan.items, leg_to)
    items: list[MissionItem] = [replace(plan.items[0], x=round(boat[0] * 1e7), y=round(boat[1] * 1e7))]
    seqs: list[int] = [0]
    for it in off:
        items.append(it)
        seqs.append(-1)
    for lat, lon in transit:
        items.append(waypoint(lat, lon, 0.0, radius))
        seqs.append(-1)
    items.append(waypoint(rlat, rlon, 0.0, radius))
    seqs.append(-1)
    for it in on:
        items.append(it)
        seqs.append(-1)
    for it in plan.items:
        if it.seq >= leg_to:
            items.append(it)
            seqs.append(it.seq)
    numbered = renumber(items, MissionType.MISSION)
    mission = replace(plan, home_lat_deg=boat[0], home_lon_deg=boat[1], items=numbered, eta_s=(),
                      task_items={k: seqs.index(v) for k, v in plan.task_items.items() if v >= leg_to})
    return Resumed(mission, tuple(seqs), rlat, rlon, slat, slon, leg_to, done_m - back,
                   tuple((float(a), float(o)) for a, o in transit), tuple(on))
