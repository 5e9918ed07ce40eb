"""
Two-point planning: search, smoothing and turns joined into a :class:`Route`,
with the metrics of the paper's Table 2.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.errors import NoPathError
from usvmission.geo import METRES_PER_NMI, LocalFrame, geodesic_length_m, metric_frame
from usvmission.grid.costs import SQUARE8, EnvironmentModel
from usvmission.grid.hexgrid import EVEN_ROW_NEIGHBOURS, ODD_ROW_NEIGHBOURS, HexGrid
from usvmission.grid.model import Model
from usvmission.grid.raster import segment_cells
from usvmission.routing.anchor import Anchor, anchor_point, checker_for
from usvmission.routing.check import MIN_STRETCH_M
from usvmission.routing.exact import (
    KEEP_OUT_M,
    ExactWater,
    corridor_path,
    narrowest_passage,
)
from usvmission.routing.search import GridPath, Method, astar
from usvmission.routing.smooth import (
    Checker,
    SmoothParams,
    raw_points,
    refine,
    smooth_paper,
)
from usvmission.routing.turns import Turn, turn_at, turns_along

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class RouteTurn:
    """A turn with its positions in lon/lat and whether its arc stays in navigable water."""

    turn: Turn
    waypoint_index: int
    lat_deg: float
    lon_deg: float
    centre_lat_deg: float
    centre_lon_deg: float
    entry_lat_deg: float
    entry_lon_deg: float
    exit_lat_deg: float
    exit_lon_deg: float
    arc_safe: bool
    frame: LocalFrame = field(repr=False, compare=False, default=None)  # type: ignore[assignment]

    def arc_lonlat(self, tolerance_m: float) -> FloatArray:
        """Points along the turn arc (entry to exit) as lon/lat, chords within ``tolerance_m``."""
        arc = self.turn.arc(tolerance_m)
        lon, lat = self.frame.to_lonlat(arc[:, 0], arc[:, 1])
        return np.column_stack([lon, lat])

    def as_dict(self) -> dict[str, object]:
        """JSON-ready summary."""
        t = self.turn
        return {
            "waypoint": self.waypoint_index, "lat": self.lat_deg, "lon": self.lon_deg, "case": t.case,
            "direction": t.direction, "heading_change_deg": round(t.heading_change_deg, 3),
            "leg_angle_deg": round(t.leg_angle_deg, 3), "critical_angle_deg": round(t.critical_angle_deg, 3),
            "arrived_radius_m": t.arrived_radius_m, "turn_radius_m": round(t.turn_radius_m, 3),
            "tangent_length_m": round(t.tangent_length_m, 3),
            "centre": [self.centre_lat_deg, self.centre_lon_deg],
            "entry": [self.entry_lat_deg, self.entry_lon_deg], "exit": [self.exit_lat_deg, self.exit_lon_deg],
            "feasible": t.feasible, "arc_safe": self.arc_safe,
        }


@dataclass(frozen=True)
class RouteMetrics:
    """The rows of the paper's Table 2."""

    distance_nmi: float
    waypoint_count: int
    traversed: int
    extended: int
    average: float
    computation_s: float
    potential_hazards: int
    turning_times: int

    def as_dict(self) -> dict[str, float | int]:
        """JSON-ready metrics."""
        return {
            "distance_nmi": round(self.distance_nmi, 4), "waypoint_count": self.waypoint_count,
            "traversed": self.traversed, "extended": self.extended, "average": round(self.average, 3),
            "computation_s": self.computation_s, "potential_hazards": self.potential_hazards,
            "turning_times": self.turning_times,
        }


@dataclass(frozen=True)
class Route:
    """A planned path between two points."""

    start_name: str
    goal_name: str
    method: str
    search: GridPath
    raw_xy: FloatArray
    xy: FloatArray
    lonlat: FloatArray
    turns: tuple[RouteTurn, ...]
    metrics: RouteMetrics
    timings_s: dict[str, float] = field(default_factory=dict, compare=False)
    berth_m: float = 0.0
    corridor: bool = False

    @property
    def waypoints_latlon(self) -> list[tuple[float, float]]:
        """Waypoints as (lat, lon)."""
        return [(float(lat), float(lon)) for lon, lat in self.lonlat]

    @property
    def length_m(self) -> float:
        """Geodesic length of the smoothed path."""
        return geodesic_length_m(self.lonlat[:, 0], self.lonlat[:, 1])


def heading_changes(xy: FloatArray, tol_rad: float = 1e-6) -> int:
    """Number of interior points where the heading changes."""
    if len(xy) < 3:
        return 0
    d = np.diff(xy, axis=0)
    ang = np.arctan2(d[:, 1], d[:, 0])
    change = np.abs((np.diff(ang) + np.pi) % (2 * np.pi) - np.pi)
    return int((change > tol_rad).sum())


def potential_hazards(env: EnvironmentModel, xy: FloatArray) -> int:
    """
    Unnavigable cells within one cell of the path (the cells it crosses and their neighbours).

    Cells off the grid count as unnavigable. Costs the path's cells, not the grid's.
    """
    grid = env.grid
    nrows, ncols = grid.shape
    if len(xy) < 2:
        return 0
    cells = [segment_cells(grid, p[0], p[1], q[0], q[1]) for p, q in zip(xy[:-1], xy[1:])]
    rows = np.concatenate([c[0] for c in cells]).astype(np.int64, copy=False)
    cols = np.concatenate([c[1] for c in cells]).astype(np.int64, copy=False)
    keep = (rows >= -1) & (rows <= nrows) & (cols >= -1) & (cols <= ncols)
    rows, cols = rows[keep], cols[keep]
    found_r, found_c = [rows], [cols]
    if isinstance(grid, HexGrid):  # only a touched cell with an unnavigable neighbour (eq. 2 n > 0) adds one
        on = (rows >= 0) & (rows < nrows) & (cols >= 0) & (cols < ncols)
        near = ~on
        near[on] = env.blocked_neighbours[rows[on], cols[on]] > 0
        rows, cols = rows[near], cols[near]
    for parity in (0, 1):
        sel = (rows & 1) == parity
        if isinstance(grid, HexGrid):
            offs = ODD_ROW_NEIGHBOURS if parity else EVEN_ROW_NEIGHBOURS
        else:
            offs = SQUARE8
        for dr, dc in offs:
            found_r.append(np.clip(rows[sel] + dr, -1, nrows))
            found_c.append(np.clip(cols[sel] + dc, -1, ncols))
    r = np.concatenate(found_r)
    c = np.concatenate(found_c)
    key = np.unique((r + 1) * (ncols + 2) + (c + 1))  # padded index: off-grid neighbours stay distinct
    r, c = key // (ncols + 2) - 1, key % (ncols + 2) - 1
    on = (r >= 0) & (r < nrows) & (c >= 0) & (c < ncols)
    blocked = ~on
    blocked[on] = ~env.navigable[r[on], c[on]]
    return int(blocked.sum())


def _turn_frame(model: Model, lonlat: FloatArray) -> LocalFrame:
    if model.frame.kind == "tmerc":
        return model.frame
    mid = lonlat.mean(axis=0)
    return metric_frame(float(mid[0]), float(mid[1]))


def route_turns(model: Model, checker: Checker, xy: FloatArray, lonlat: FloatArray) -> tuple[RouteTurn, ...]:
    """
    Turn geometry at every interior waypoint, each arc checked against the environment model.

    An arc that leaves navigable water (or is less safe than its legs) is repaired by tightening it
    toward the minimum turn radius; one that is still unsafe at the minimum keeps ``arc_safe`` false, is
    not exported as turn data, and is reported by :func:`unsafe_turns`.
    """
    frame = _turn_frame(model, lonlat)
    pts_m = np.column_stack(frame.to_xy(lonlat[:, 0], lonlat[:, 1]))
    rmin = model.vessel.min_turn_radius_m

    def safe(turn: Turn, limit: float) -> bool:
        arc_m = turn.arc(tolerance_m=0.5)
        alon, alat = frame.to_lonlat(arc_m[:, 0], arc_m[:, 1])
        ax, ay = model.frame.to_xy(alon, alat)
        arc = np.column_stack([ax, ay])
        return all(checker.ok(arc[i], arc[i + 1], limit) for i in range(len(arc) - 1))

    out = []
    for turn in turns_along(pts_m, model.vessel):
        k = turn.index
        limit = max(checker.max_weight(xy[k - 1], xy[k]), checker.max_weight(xy[k], xy[k + 1]))
        ok = safe(turn, limit)
        if not ok and turn.turn_radius_m > rmin:
            half = math.radians(turn.leg_angle_deg) / 2
            for scale in (0.7, 0.5, 0.35, 0.25, 0.0):
                radius = max(rmin, turn.turn_radius_m * scale)
                tighter = turn_at(pts_m[k - 1], pts_m[k], pts_m[k + 1], model.vessel, k,
                                  min(turn.tangent_length_m, radius / math.tan(half)) if half > 0 else 0.0)
                if tighter is not None and tighter.feasible and safe(tighter, limit):
                    turn, ok = tighter, True
                    break
                if radius == rmin:
                    break
        clon, clat = frame.to_lonlat([turn.centre_xy[0], turn.entry_xy[0], turn.exit_xy[0]],
                                     [turn.centre_xy[1], turn.entry_xy[1], turn.exit_xy[1]])
        out.append(RouteTurn(
            turn, k, float(lonlat[k, 1]), float(lonlat[k, 0]), float(clat[0]), float(clon[0]),
            float(clat[1]), float(clon[1]), float(clat[2]), float(clon[2]), ok, frame,
        ))
    return tuple(out)


def unsafe_turns(turns: tuple[RouteTurn, ...], min_turn_radius_m: float, most: int = 3) -> list[str]:
    """
    One line per turn whose arc could not be made safe (the radii tried named: planned down to the minimum); more
    than ``most`` of them are said in one line, the first few named.
    """
    bad = [t for t in turns if not t.arc_safe]
    if len(bad) > most:
        named = ", ".join(f"{t.waypoint_index} ({t.turn.heading_change_deg:.0f} deg)" for t in bad[:most])
        return [f"{len(bad)} turns (at waypoints {named}, ...) have no safe arc down to the vessel's minimum turn "
                f"radius {min_turn_radius_m:g} m: they are not given to the vehicle as turn data (the report's "
                "turns list them all)"]
    return [f"the turn at waypoint {t.waypoint_index} ({t.lat_deg:.6f}, {t.lon_deg:.6f}, a {t.turn.heading_change_deg:.1f} "
            f"degree bend) has no safe arc from its planned radius {t.turn.turn_radius_m:.1f} m down to the vessel's "
            f"minimum turn radius {min_turn_radius_m:g} m: it is not given to the vehicle as turn data"
            for t in bad]


def plan_route(
    model: Model,
    start_latlon: tuple[float, float],
    goal_latlon: tuple[float, float],
    method: Method = "guided",
    smooth: bool = True,
    smooth_params: SmoothParams = SmoothParams(),
    names: tuple[str, str] = ("start", "goal"),
) -> Route:
    """
    Plan between two lat/lon points on a model.

    Each point joins the grid by a straight leg checked on the chart's exact geometry
    (:func:`~usvmission.routing.anchor.anchor_point`); where the grid's cells block a passage the water has,
    the leg follows the exact corridor instead (:func:`corridor_route`).

    Raises
    ------
    OutsideChartError, BlockedPointError
        A point is off the chart or not navigable.
    NoPathError
        No navigable path joins them at the clearance (naming the enclosed point and any narrow passage).
    """
    t0 = time.perf_counter()
    s = anchor_point(model, names[0], *start_latlon)
    g = anchor_point(model, names[1], *goal_latlon)
    return route_between(model, s, g, method, smooth, smooth_params, t0)


def route_between(model: Model, s: Anchor, g: Anchor, method: Method = "guided", smooth: bool = True,
                  smooth_params: SmoothParams = SmoothParams(), t0: float | None = None, turns: bool = True) -> Route:
    """The route between two anchored points: the grid's search where it connects them, else the exact corridor;
    without ``turns``, no turn geometry (:func:`route_turns`) is worked out (a caller judging the waypoints as
    sailed itself: a survey's transits, half its time on a reef field)."""
    t0 = time.perf_counter() if t0 is None else t0
    names = (s.name, g.name)
    blocked: NoPathError | None = None
    if s.cell is not None and g.cell is not None:
        try:
            path = astar(model.env, s.cell, g.cell, method, names)
        except NoPathError as exc:
            blocked = exc
        else:
            return route_from_path(model, path, s, g, method, smooth, smooth_params, search_s=time.perf_counter() - t0,
                                   turns=turns)
    if model.exact is None:
        raise blocked or NoPathError(*names, "a point's cell touches unnavigable area (use a smaller hex side)")
    return corridor_route(model, s, g, method, turns)


def corridor_route(model: Model, s: Anchor, g: Anchor, method: str = "guided", turns: bool = True) -> Route:
    """
    The route along the exact corridor of the navigable water, where the grid's cells block it (with its turns'
    geometry where ``turns``).

    Raises
    ------
    NoPathError
        The water does not connect the points at the clearance: names the enclosed point and, where the
        water is joined only by a passage narrower than twice the clearance, where it is and how wide.
    """
    exact = model.exact
    assert exact is not None
    t0 = time.perf_counter()
    a, b = s.outer, g.outer
    core = corridor_path(exact, a, b)
    if core is None:
        raise NoPathError(s.name, g.name, _enclosed(model, exact, s, g, a, b))
    core = least_penalised(model, exact, a, b, core)
    xy = np.concatenate([s.lead[: s.outer_index], core, g.lead[: g.outer_index][::-1]])
    elapsed = time.perf_counter() - t0
    length = float(np.hypot(*np.diff(xy, axis=0).T).sum())
    pitch = math.sqrt(3.0) * model.grid.side if isinstance(model.grid, HexGrid) else model.grid.side
    empty = np.empty(0, dtype=np.int64)
    path = GridPath(empty, empty, length / pitch, 0, 0, elapsed)
    return _finish(model, path, xy, xy, method, (s.name, g.name), elapsed, 0.0, s.berth_m + g.berth_m, turns)


def least_penalised(model: Model, exact: ExactWater, a: FloatArray, b: FloatArray, core: FloatArray) -> FloatArray:
    """
    The corridor weighed as the grid weighs cells: of ``core`` (the shortest way through the water) and the
    corridors kept out of the avoided areas, then out of every penalised area (:attr:`ExactWater.penalised`), the
    cheapest when each metre inside an area costs its policy factor (``avoid_factor``, ``caution_factor``); one
    running against a traffic lane (as ``check`` judges it) is tried again kept out of those lane parts, and taken
    only when nothing else is.
    """
    policy = model.area.policy
    factor = {1: policy.caution_factor, 2: policy.avoid_factor}
    areas = exact.penalised
    lanes = model.area.lanes
    line = shapely.LineString(core)
    if not areas and not any(shapely.intersects(lane.geometry, line) for lane in lanes):
        return core

    def against(xy: FloatArray) -> list[int]:
        return [k for k, lane in enumerate(lanes)
                if sum(lane.against_m(xy[i:i + 2])[0] for i in range(len(xy) - 1)) >= MIN_STRETCH_M]

    def cost(xy: FloatArray) -> tuple[int, float]:  # against no lane first, then the cost
        way = shapely.LineString(xy)
        inside = {lv: float(shapely.length(shapely.intersection(way, inner))) for lv, (_, inner) in areas.items()}
        extra = sum((factor[lv] - 1.0) * (inside[lv] - inside.get(lv + 1, 0.0)) for lv in inside)
        return len(against(xy)), float(shapely.length(way)) + extra

    best, best_cost = core, cost(core)
    if best_cost == (0, float(shapely.length(line))):
        return core
    for lv in (None, *sorted(areas, reverse=True)):  # as it is, out of the avoided areas, out of every area
        water = exact if lv is None else exact.without(f"penalty>={lv}", areas[lv][0])
        way = core if lv is None else corridor_path(water, a, b)
        if way is None:
            continue
        tries = [way]
        wrong = against(way)
        if wrong:  # the same, kept out of the lane parts it runs against
            lane_out = shapely.buffer(shapely.union_all([lanes[k].geometry for k in wrong]), KEEP_OUT_M, quad_segs=2)
            again = corridor_path(water.without(f"lanes {wrong}", lane_out), a, b)
            tries += [again] if again is not None else []
        for xy in tries:
            c = cost(xy)
            if c < best_cost:
                best, best_cost = xy, c
    return best


def _enclosed(model: Model, exact: ExactWater, s: Anchor, g: Anchor, a: FloatArray, b: FloatArray) -> str:
    parts = exact.parts
    ka, kb = exact.part_of(a), exact.part_of(b)
    area_of = {k: float(shapely.area(parts[k])) if k >= 0 else 0.0 for k in (ka, kb)}
    inner = s if area_of[ka] <= area_of[kb] else g
    text = (f"no navigable path: {inner.name} ({inner.lat_deg:.6f}, {inner.lon_deg:.6f}) is enclosed: the water that keeps the "
            f"{exact.clearance_m:g} m clearance round it ({area_of[min((ka, kb), key=lambda k: area_of[k])] / 1e6:.3f} "
            "km2) does not reach the other point")
    narrow = narrowest_passage(exact, a, b)
    if narrow is not None:
        lon, lat = model.frame.to_lonlat(narrow.x, narrow.y)
        text += (f"; the water joins them through a passage {narrow.width_m:.0f} m wide at {float(lat):.6f}, "
                 f"{float(lon):.6f}, narrower than twice the clearance ({2 * exact.clearance_m:g} m)")
    return text


def route_from_path(
    model: Model, path: GridPath, start: Anchor | tuple[float, float], goal: Anchor | tuple[float, float],
    method: str, smooth: bool = True, smooth_params: SmoothParams = SmoothParams(),
    names: tuple[str, str] = ("start", "goal"), search_s: float | None = None, turns: bool = True,
) -> Route:
    """Smooth a searched cell path, join each point's lead to it, and add its turns (smoothed, where ``turns``) and
    metrics."""
    t1 = time.perf_counter()
    env = model.env
    s = start if isinstance(start, Anchor) else _direct(model, names[0], start)
    g = goal if isinstance(goal, Anchor) else _direct(model, names[1], goal)
    pts = raw_points(env, path.rows, path.cols, s.lead[-1], g.lead[-1])
    weights = env.weights_at(path.rows, path.cols)
    checker = Checker(env)
    if smooth and len(pts) > 2:
        idx = smooth_paper(checker, pts, weights)
        xy = pts[idx]
        if smooth_params.refine:
            idx, xy = refine(checker, pts, weights, idx, smooth_params)
    else:
        xy = pts
    if len(s.lead) > 1 or len(g.lead) > 1:
        pts = np.concatenate([s.lead[:-1], pts, g.lead[:-1][::-1]])
        xy = np.concatenate([s.lead[:-1], xy, g.lead[:-1][::-1]])
        if smooth:
            xy = _shortcut_ends(checker_for(model), xy, len(s.lead) - 1, len(g.lead) - 1)
    search_time = path.time_s if search_s is None else search_s
    return _finish(model, path, pts, xy, method, (s.name, g.name), search_time, time.perf_counter() - t1,
                   s.berth_m + g.berth_m, smooth and turns)


def _direct(model: Model, name: str, latlon: tuple[float, float]) -> Anchor:
    x, y = model.frame.to_xy(latlon[1], latlon[0])
    return Anchor(name, latlon[0], latlon[1], None, np.array([[float(x), float(y)]]))


def _shortcut_ends(checker: Checker, xy: FloatArray, lead_s: int, lead_g: int) -> FloatArray:
    """Drop waypoints after a start lead (and before a goal lead) that a straight leg clears."""
    pts = list(xy)
    for end in ("start", "goal"):
        lead = lead_s if end == "start" else lead_g
        if not lead:
            continue
        seq = pts if end == "start" else pts[::-1]
        a = lead - 1 if lead > 1 else 0  # a berth lead keeps its own leg; shortcut from where it ends
        best = a + 1
        for j in range(min(len(seq) - 1, a + 12), a + 1, -1):
            if checker.max_weight(seq[a], seq[j]) < np.inf:
                best = j
                break
        seq = seq[: a + 1] + seq[best:]
        pts = seq if end == "start" else seq[::-1]
    return np.array(pts)


def _finish(model: Model, path: GridPath, pts: FloatArray, xy: FloatArray, method: str, names: tuple[str, str],
            search_time: float, smooth_time: float, berth_m: float, with_turns: bool) -> Route:
    t2 = time.perf_counter()
    lon, lat = model.frame.to_lonlat(xy[:, 0], xy[:, 1])
    lonlat = np.column_stack([lon, lat])
    turns = route_turns(model, checker_for(model), xy, lonlat) if with_turns else ()
    t3 = time.perf_counter()
    metrics = RouteMetrics(
        distance_nmi=geodesic_length_m(lon, lat) / METRES_PER_NMI,
        waypoint_count=len(xy),
        traversed=path.traversed,
        extended=path.extended,
        average=path.average,
        computation_s=search_time + smooth_time,
        potential_hazards=potential_hazards(model.env, xy),
        turning_times=heading_changes(xy),
    )
    timings = {"search": search_time, "smooth": smooth_time, "turns": t3 - t2}
    return Route(names[0], names[1], method, path, pts, xy, lonlat, turns, metrics, timings, berth_m,
                 corridor=not path.rows.size)


def reversed_route(model: Model, route: Route, path: GridPath) -> Route:
    """The same smoothed path sailed the other way (segment checks are symmetric), with its own turns."""
    xy = route.xy[::-1].copy()
    lonlat = route.lonlat[::-1].copy()
    t0 = time.perf_counter()
    turns = route_turns(model, checker_for(model), xy, lonlat)
    metrics = replace(route.metrics, traversed=path.traversed, extended=path.extended, average=path.average)
    timings = {**route.timings_s, "turns": time.perf_counter() - t0}
    return Route(route.goal_name, route.start_name, route.method, path, route.raw_xy[::-1].copy(), xy, lonlat,
                 turns, metrics, timings, route.berth_m, route.corridor)
