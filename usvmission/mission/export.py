"""From a plan to a :class:`~usvmission.mission.Mission`: waypoints, turns, fences, rally."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from usvmission.mission.fence import Fences, build_fences
from usvmission.mission.fencestore import FenceStorage
from usvmission.mission.items import (
    Mission,
    MissionItem,
    MissionParams,
    densified_waypoints,
    mission_items,
    renumber,
    to_e7,
    vehicle_parameters,
)
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.mission.split import split_mission
from usvmission.planner import PlanResult


def fence_items(fences: Fences) -> tuple[MissionItem, ...]:
    """FENCE_POLYGON_VERTEX_INCLUSION/EXCLUSION items, param1 = vertex count on every vertex."""
    items: list[MissionItem] = []
    for cmd, rings in ((MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION, fences.inclusion),
                       (MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION, fences.exclusion)):
        for ring in rings:
            for lon, lat in ring:
                items.append(MissionItem(0, MavFrame.GLOBAL, cmd, autocontinue=0, param1=float(len(ring)),
                                         x=to_e7(float(lat)), y=to_e7(float(lon))))
    return renumber(items, MissionType.FENCE)


def own_fence(model: object, mission: Mission, params: MissionParams) -> tuple[tuple[MissionItem, ...], Fences]:
    """The fence of a mission's own waypoints (home first), as :func:`build_fences` makes it."""
    route = np.array([[mission.home_lon_deg, mission.home_lat_deg]] +
                     [[it.lon_deg, it.lat_deg] for it in mission.waypoints()], dtype=float)
    fences = build_fences(model, route, params.fence_margin_m, params.fence_max_vertices, params.fence_total_vertices,
                          FenceStorage(params.fence_storage_bytes))
    return fence_items(fences), fences


def rally_items(points: list[tuple[float, float]]) -> tuple[MissionItem, ...]:
    """NAV_RALLY_POINT items (frame GLOBAL_RELATIVE_ALT, alt 0)."""
    items = [MissionItem(0, MavFrame.GLOBAL_RELATIVE_ALT, MavCmd.NAV_RALLY_POINT, autocontinue=0,
                         x=to_e7(lat), y=to_e7(lon)) for lat, lon in points]
    return renumber(items, MissionType.RALLY)


def survey_spans(lines: tuple[tuple[int, int, int], ...]) -> list[tuple[int, int]]:
    """Per survey, the route's waypoints from its first line's start to its last line's end: its lines and the
    turns and joins between them, already laid as the boat sails them (:mod:`usvmission.routing.survey`), so they
    are exported as they are, never densified again."""
    spans: dict[int, tuple[int, int]] = {}
    for s, e, k in lines:
        first, last = spans.get(k, (s, e))
        spans[k] = (min(first, s), max(last, e))
    return list(spans.values())


def mission_from_plan(result: PlanResult, params: MissionParams = MissionParams(),
                      split: bool = False) -> tuple[Mission, Fences | None]:
    """
    Build the mission of a plan: waypoints (turn arcs densified), the hold at each task point (and at the start,
    a waypoint there, where the start has a ``dwell_s``: a fleet boat's wait), and each survey's
    ``line_start`` / ``line_end`` command after its lines' first and last waypoints (those are never densified).

    Raises
    ------
    MissionLimitError
        More items than ``params.item_limit`` (unless ``split``: then the one mission holds them all, for
        :func:`missions_from_plan` to split).
    """
    route = result.route
    vessel = result.spec.vessel
    stops = {k: (p.name, p.dwell_s) for k, p in route.stops.items() if k > 0}
    marks = {k for s, e, _ in route.lines for k in (s, e)}
    laid = {k for first, last in survey_spans(route.lines) for k in range(first, last + 1)}  # turns already planned
    turns = []
    if params.densify_turns:
        turns = [(t.waypoint_index, t.arc_lonlat(params.arc_tolerance_m)) for t in route.turns
                 if t.arc_safe and t.turn.feasible and t.waypoint_index not in stops and t.waypoint_index not in marks
                 and t.waypoint_index not in laid]
    index: dict[int, int] = {}
    points = densified_waypoints(route.lonlat, stops, turns, index)
    spec = result.spec
    if spec.start_known and spec.start.dwell_s > 0:  # held at the start first (a fleet boat's wait): where it is
        points.insert(0, (spec.start.lat_deg, spec.start.lon_deg, spec.start.dwell_s, None))
        index = {k: v + 1 for k, v in index.items()}
    after: dict[int, list[MissionItem]] = {}
    for s, e, k in route.lines:
        survey = result.spec.surveys[k]
        for at, action in ((s, survey.line_start), (e, survey.line_end)):
            if action is not None:
                after.setdefault(index.get(at, -1), []).append(action.item())
    # home: the start, or where the first survey's first line (or its run-in) begins
    home = (spec.start.lat_deg, spec.start.lon_deg) if spec.start_known else \
        (to_e7(float(route.lonlat[0, 1])) / 1e7, to_e7(float(route.lonlat[0, 0])) / 1e7)
    items, tasks = mission_items(home, points, vessel, params, after, check_limit=not split)
    fences = None
    fence: tuple[MissionItem, ...] = ()
    if params.fence:
        pts = np.array([[lon, lat] for lat, lon, _, _ in points], dtype=float)
        full = np.vstack([[home[1], home[0]], pts])
        fences = build_fences(result.model, full, params.fence_margin_m, params.fence_max_vertices,
                              params.fence_total_vertices, FenceStorage(params.fence_storage_bytes))
        fence = fence_items(fences)
    goal = result.spec.goal  # the rally point: the goal, or with an open end the start
    rally = rally_items([(goal.lat_deg, goal.lon_deg) if goal is not None else home]) if params.rally else ()
    mission = Mission(home[0], home[1], items, fence, rally, tasks, vehicle_parameters(vessel, fence=bool(fence)),
                      vessel.cruise_speed_mps, params.dialect,
                      item_etas_s(result, items, points, index, home_first=params.dialect == "ardupilot"), spec.depart_s)
    return mission, fences


def item_etas_s(result: PlanResult, items: tuple[MissionItem, ...], points: list[tuple[float, float, float, str | None]],
                index: dict[int, int], home_first: bool = True) -> tuple[float, ...]:
    """
    When the boat reaches each item, seconds after it leaves: each route waypoint at the plan's own time for it
    (over the ground in its current, holds and the wait at the start included), a turn's arc points between by
    distance, a command item at the time of the waypoint before it, home at 0.
    """
    times = result.leg_times_s()
    if not times:
        return ()
    wait = result.spec.start.dwell_s if result.spec.start_known else 0.0
    t0 = times[0][0]
    known = {index[k]: times[k - 1][1] - t0 + wait for k in range(1, len(times) + 1) if k in index}
    if wait > 0:
        known[0] = 0.0  # the hold at the start: there at once
    at = np.array([[lat, lon] for lat, lon, _, _ in points], dtype=float).reshape(-1, 2)
    metres = (at - at[:1]) * [110_540.0, 111_320.0 * np.cos(np.radians(at[0, 0]))] if len(at) else at
    along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(metres, axis=0).T))]) if len(at) else np.zeros(0)
    pins = sorted(known)
    eta_points = np.interp(along, along[pins], [known[p] for p in pins]) if pins else np.zeros(len(at))
    out: list[float] = []
    nav = 0
    for k, it in enumerate(items):
        if k == 0 and home_first:
            out.append(0.0)
        elif it.command == MavCmd.NAV_WAYPOINT and nav < len(eta_points):
            out.append(round(float(eta_points[nav]), 1))
            nav += 1
        else:
            out.append(out[-1] if out else 0.0)
    return tuple(out)


def missions_from_plan(result: PlanResult, params: MissionParams = MissionParams()) -> tuple[tuple[Mission, ...],
                                                                                               Fences | None]:
    """
    The plan's mission, split where it holds more than ``params.item_limit`` items into missions that each start
    where the last ended (:func:`~usvmission.mission.split.split_mission`), each with the fence of its own part and
    the rally point.

    Raises
    ------
    MissionLimitError
        The limit leaves no room for one waypoint and its actions.
    """
    mission, fences = mission_from_plan(result, params, split=True)
    switches = [(sv.line_start.item(), sv.line_end.item() if sv.line_end else None)
                for sv in result.spec.surveys if sv.line_start is not None]
    parts = split_mission(mission, params.item_limit, switches)
    if len(parts) > 1 and params.fence:  # each part its own fence: a shorter route, a tighter fence
        parts = tuple(replace(part, fence=own_fence(result.model, part, params)[0]) for part in parts)
    return parts, fences


def with_home(mission: Mission, lat: float, lon: float) -> Mission:
    """The same mission with another home position (item 0 for ArduPilot)."""
    items = list(mission.items)
    if mission.dialect == "ardupilot" and items:
        items[0] = replace(items[0], x=to_e7(lat), y=to_e7(lon))
    return replace(mission, home_lat_deg=lat, home_lon_deg=lon, items=tuple(items))
