"""
Changing the rest of a running mission: task points added or removed, survey lines skipped, no-go areas avoided.

ArduPilot Rover 4.6.2, given a whole new mission while in AUTO (measured on its SITL, README "Amend"), keeps its
current item's *index*, says "Auto mission changed, restarted command", and sails at once to the new mission's
item at that index. So the amended mission keeps every item before the one being sailed to as the vehicle holds
it, and puts the amended rest from that index on: the boat goes on without a restart from item 1.

Everything here works on :class:`~usvmission.mission.items.Mission` values in lon/lat, with the legs that change
routed by the caller's ``route`` (the chart router with the no-go areas); nothing talks to a vehicle.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import shapely

from usvmission.errors import AmendError
from usvmission.geo import LocalFrame, metric_frame
from usvmission.mission.items import Mission, MissionItem, renumber, waypoint
from usvmission.mission.mavenums import MavCmd, MissionType
from usvmission.mission.resume import SENSOR_COMMANDS, sensors_at

#: The way between two (lat, lon) points without either end: the caller's router.
Route = Callable[[tuple[float, float], tuple[float, float]], Sequence[tuple[float, float]]]


@dataclass(frozen=True)
class Amendment:
    """
    What to change in the rest of a mission.

    Parameters
    ----------
    add
        Task points (lat, lon, hold seconds) to visit, each put where it lengthens the rest least.
    remove
        Waypoints (seqs of the mission the vehicle holds) not to visit.
    skip_lines
        Survey lines (numbered 1.. in the held mission's order, :func:`survey_lines`) not to survey.
    avoid
        No-go areas (lon/lat polygons): waypoints inside one (or within ``clearance_m`` of it) are dropped and the
        legs that cross one are routed round it.
    clearance_m
        How far the rest keeps from a no-go area (the vessel's hazard clearance).
    """

    add: tuple[tuple[float, float, float], ...] = ()
    remove: tuple[int, ...] = ()
    skip_lines: tuple[int, ...] = ()
    avoid: tuple[shapely.Geometry, ...] = ()
    clearance_m: float = 0.0

    def empty(self) -> bool:
        """Nothing to change."""
        return not (self.add or self.remove or self.skip_lines or self.avoid)


@dataclass(frozen=True)
class _Stop:
    """A waypoint of the rest (or the boat, ``item`` None) with the commands that follow it."""

    lat_deg: float
    lon_deg: float
    item: MissionItem | None
    after: tuple[MissionItem, ...]
    origin: int  # its seq in the held mission; -1 new, -2 the boat


@dataclass(frozen=True)
class Amended:
    """The amended mission and what changed."""

    mission: Mission
    origin: tuple[int, ...]  # per item of ``mission``: its seq in the held mission, -1 for a new item
    current: int  # the index the vehicle keeps: the first item of the amended rest
    added: tuple[int, ...]  # seqs (in ``mission``) of the task points added
    removed: tuple[int, ...]  # held seqs not visited any more (asked, in a no-go area, or a skipped line's end)
    in_no_go: tuple[int, ...]  # held seqs dropped because they lie in a no-go area
    rerouted: int  # legs routed anew
    notes: tuple[str, ...] = field(default=())


def survey_lines(mission: Mission) -> list[tuple[int, int]]:
    """
    The survey lines of a mission: (seq of the waypoint it starts at, seq of the one it ends at), in order, each a
    leg sailed with a sensor on (a relay, servo or camera trigger the mission switches).
    """
    wps = [it.seq for it in mission.waypoints()]
    out = []
    for a, b in zip(wps, wps[1:]):
        if sensors_at(mission.items, b)[0]:
            out.append((a, b))
    return out


def _stops(held: Mission, current: int, boat: tuple[float, float]) -> list[_Stop]:
    stops = [_Stop(boat[0], boat[1], None, (), -2)]
    for it in held.items[current:]:
        if it.command == MavCmd.NAV_WAYPOINT:
            stops.append(_Stop(it.lat_deg, it.lon_deg, it, (), it.seq))
        else:
            last = stops[-1]
            stops[-1] = replace(last, after=(*last.after, it))
    return stops


def _sensing_into(held: Mission, stops: list[_Stop]) -> set[int]:
    """Indexes k of ``stops`` whose leg from k-1 is sailed with a sensor on (a survey line)."""
    return {k for k, s in enumerate(stops) if s.origin > 0 and sensors_at(held.items, s.origin)[0]}


def _drop(stops: list[_Stop], k: int) -> list[_Stop]:
    """Stop ``k`` not visited: its commands move to the stop before it (the sensor state and speed stay right)."""
    prev = stops[k - 1]
    stops = [*stops[:k - 1], replace(prev, after=(*prev.after, *stops[k].after)), *stops[k + 1:]]
    return stops


def amend_mission(held: Mission, current: int, boat: tuple[float, float], change: Amendment, route: Route,
                  arrived_m: float = 0.0) -> Amended:
    """
    The mission ``held`` with its rest from item ``current`` changed, for a boat at ``boat`` sailing to it.

    Parameters
    ----------
    held
        The mission the vehicle holds (ArduPilot dialect, home at item 0).
    current
        The item the vehicle sails to (its MISSION_CURRENT).
    boat
        Where the boat is (lat, lon).
    change
        What to change.
    route
        The safe way between two points (used for every leg that is new or crosses a no-go area).
    arrived_m
        The arrived radius of new waypoints (0: the held item's at ``current``, else 10 m).

    Raises
    ------
    AmendError
        An item to remove is not a waypoint of the rest, a line number is not one of the mission's lines, a point
        to add lies in a no-go area; and whatever ``route`` raises (a point on land, no way round an area).
    """
    if held.dialect != "ardupilot":
        raise AmendError("amend changes ArduPilot missions (home at item 0)")
    if any(it.command == MavCmd.DO_JUMP for it in held.items):
        raise AmendError("the mission has DO_JUMP items: an amended rest would move their targets")
    if not 1 <= current < len(held.items):
        raise AmendError(f"the vehicle's current item is {current}: the mission it holds has items 1-"
                         f"{len(held.items) - 1}; nothing is under way to amend")
    frame = metric_frame(boat[1], boat[0])
    areas = _no_go(change, frame)
    drawn, area = areas if areas is not None else (None, None)
    stops = _stops(held, current, boat)
    by_seq = {it.seq: it for it in held.items}
    radius = arrived_m or (by_seq[current].param2 if by_seq[current].command == MavCmd.NAV_WAYPOINT else 0.0) or 10.0
    notes: list[str] = []
    removed: list[int] = []
    in_no_go: list[int] = []
    lines = survey_lines(held)
    ends = {b: n for n, (_, b) in enumerate(lines, 1)}
    for seq in change.remove:
        hit = [k for k, s in enumerate(stops) if s.origin == seq]
        if not hit:
            what = "already passed" if 0 < seq < current else "not a waypoint of the mission"
            raise AmendError(f"item {seq} cannot be removed: {what} (the rest is items {current}-{len(held.items) - 1})")
        if seq in ends:
            raise AmendError(f"item {seq} ends survey line {ends[seq]}: skip the line (--skip-line {ends[seq]})")
    for n in change.skip_lines:
        if not 1 <= n <= len(lines):
            raise AmendError(f"survey line {n}: the mission has {len(lines)} lines (1-{len(lines)})" if lines
                             else f"survey line {n}: the mission has no survey lines")
        a, b = lines[n - 1]
        if b < current:
            raise AmendError(f"survey line {n} (items {a}-{b}) was already surveyed")
    for n in change.skip_lines:  # a line's end and its sensor commands go; its start stays (a safe point)
        a, b = lines[n - 1]
        on, off = sensors_at(held.items, b)
        switch = {(int(it.command), it.param1) for it in on}
        k = next(k for k, s in enumerate(stops) if s.origin == b)
        if a >= current:
            j = next(j for j, s in enumerate(stops) if s.origin == a)
            stops[j] = replace(stops[j], after=tuple(c for c in stops[j].after if not _switches(c, switch)))
            stops[k] = replace(stops[k], after=tuple(c for c in stops[k].after if not _switches(c, switch)))
        else:  # the line being sailed: its sensors off now, from where the boat is
            stops[0] = replace(stops[0], after=(*stops[0].after, *off))
            stops[k] = replace(stops[k], after=tuple(c for c in stops[k].after if not _switches(c, switch)))
        stops = _drop(stops, k)
        removed.append(b)
    for seq in change.remove:
        k = next(k for k, s in enumerate(stops) if s.origin == seq)
        stops = _drop(stops, k)
        removed.append(seq)
    if area is not None:
        k = 1
        while k < len(stops):
            if _inside(area, frame, stops[k]):
                in_no_go.append(stops[k].origin)
                stops = _drop(stops, k)
            else:
                k += 1
        if in_no_go:
            notes.append(f"{len(in_no_go)} waypoint(s) of the rest lie in the no-go area and are not visited (items "
                         f"{', '.join(str(s) for s in in_no_go)})")
    sensing = _sensing_into(held, stops)
    added_at: list[int] = []
    for lat, lon, hold_s in change.add:
        stop = _Stop(lat, lon, waypoint(lat, lon, hold_s, radius), (), -1)
        if area is not None and _inside(area, frame, stop):
            raise AmendError(f"the task point {lat:.6f}, {lon:.6f} lies in the no-go area (or within "
                             f"{change.clearance_m:g} m of it)")
        k = _cheapest(stops, stop, frame, sensing)
        stops.insert(k, stop)
        sensing = {j + 1 if j >= k else j for j in sensing}
        added_at = [j + 1 if j >= k else j for j in added_at] + [k]
    items, origin, rerouted, added = _items(held, current, stops, areas, frame, route, radius, set(added_at))
    mission = replace(held, items=renumber(items, MissionType.MISSION), eta_s=(),
                      task_items={k: origin.index(v) for k, v in held.task_items.items() if v in origin})
    return Amended(mission, tuple(origin), current, tuple(added), tuple(removed + in_no_go), tuple(in_no_go),
                   rerouted, tuple(notes))


def _switches(item: MissionItem, switch: set[tuple[int, float]]) -> bool:
    key = (int(item.command), item.param1 if item.command != MavCmd.DO_SET_CAM_TRIGG_DIST else 0.0)
    return item.command in SENSOR_COMMANDS and key in switch


def _no_go(change: Amendment, frame: LocalFrame) -> tuple[shapely.Geometry, shapely.Geometry] | None:
    """The no-go areas in ``frame``: as drawn, and with the clearance round them."""
    if not change.avoid:
        return None

    def to_xy(c: np.ndarray) -> np.ndarray:
        xs, ys = frame.to_xy(c[:, 0], c[:, 1])
        return np.column_stack([xs, ys])

    drawn = shapely.union_all([shapely.transform(g, to_xy) for g in change.avoid])
    return drawn, (drawn.buffer(change.clearance_m) if change.clearance_m > 0 else drawn)


def _xy(frame: LocalFrame, s: _Stop) -> tuple[float, float]:
    x, y = frame.to_xy([s.lon_deg], [s.lat_deg])
    return float(x[0]), float(y[0])


def _inside(area: shapely.Geometry, frame: LocalFrame, s: _Stop) -> bool:
    return bool(area.intersects(shapely.Point(*_xy(frame, s))))


def _cheapest(stops: list[_Stop], new: _Stop, frame: LocalFrame, sensing: set[int]) -> int:
    """Where ``new`` lengthens the rest least (straight legs), never inside a survey line nor before the boat."""
    p = _xy(frame, new)
    pts = [_xy(frame, s) for s in stops]
    best, at = math.inf, len(stops)
    for k in range(1, len(stops) + 1):
        if k in sensing:
            continue
        a = pts[k - 1]
        if k < len(stops):
            b = pts[k]
            cost = math.dist(a, p) + math.dist(p, b) - math.dist(a, b)
        else:
            cost = math.dist(a, p)
        if cost < best - 1e-9:
            best, at = cost, k
    return at


def _items(held: Mission, current: int, stops: list[_Stop], areas: tuple[shapely.Geometry, shapely.Geometry] | None,
           frame: LocalFrame,
           route: Route, radius: float, added: set[int]) -> tuple[list[MissionItem], list[int], int, list[int]]:
    """The prefix as held, then each stop of the rest, with the legs that are new or come within the clearance of a
    no-go area routed anew."""
    items = list(held.items[:current])
    origin = [it.seq for it in items]
    rerouted = 0
    new_seqs: list[int] = []
    for k, s in enumerate(stops):
        items.extend(s.after if k == 0 else ())
        origin.extend([c.seq for c in s.after] if k == 0 else [])
        if k == 0:
            continue
        prev = stops[k - 1]
        adjacent = prev.origin != -1 and s.origin != -1 and _next_waypoint(held, prev.origin, current) == s.origin
        near = areas is not None and shapely.LineString([_xy(frame, prev), _xy(frame, s)]).intersects(areas[1])
        if not adjacent or near:
            inner = route((prev.lat_deg, prev.lon_deg), (s.lat_deg, s.lon_deg))
            if areas is not None:
                _check_clear(areas[0], frame, prev, s, inner)
            for lat, lon in inner:
                items.append(waypoint(lat, lon, 0.0, radius))
                origin.append(-1)
            rerouted += 1
        if s.item is None:
            continue
        if k in added:
            new_seqs.append(len(items))
        items.append(s.item)
        origin.append(s.origin)
        items.extend(s.after)
        origin.extend(c.seq for c in s.after)
    return items, origin, rerouted, new_seqs


def _next_waypoint(held: Mission, seq: int, current: int) -> int:
    """The held waypoint after ``seq`` (for the boat, -2: the one being sailed to)."""
    if seq == -2:
        return current if held.items[current].command == MavCmd.NAV_WAYPOINT else _next_waypoint(held, current, current)
    for it in held.items[seq + 1:]:
        if it.command == MavCmd.NAV_WAYPOINT:
            return it.seq
    return -3


def _check_clear(area: shapely.Geometry, frame: LocalFrame, a: _Stop, b: _Stop,
                 inner: Sequence[tuple[float, float]]) -> None:
    lats = [a.lat_deg, *(p[0] for p in inner), b.lat_deg]
    lons = [a.lon_deg, *(p[1] for p in inner), b.lon_deg]
    xs, ys = frame.to_xy(lons, lats)
    if shapely.LineString(list(zip(xs, ys))).intersects(area):
        raise AmendError(f"the way from {a.lat_deg:.6f}, {a.lon_deg:.6f} to {b.lat_deg:.6f}, {b.lon_deg:.6f} enters "
                         "the no-go area: the chart the route was planned on does not hold it")
