"""
A fleet's plan: the spec's task points and survey lines shared among its ``[[boat]]`` tables so that the last boat
finishes as early as possible, each boat's route, and the waits that keep every two boats ``separation_m`` apart.

``plan_fleet(spec)``: the charts read once, one model for the water every boat can sail (the strictest draft,
clearances and air draft of the boats), the surveys laid on it, the sailing distances between every boat's start,
task point and line end (:func:`~usvmission.routing.leg_matrix.leg_distances_m`), the split
(:func:`~usvmission.tour.vrp.split_jobs`, each boat at its own speed), then each boat's way: the straight leg where
it keeps the clearance, else the shortest way through the water, each line sailed whole. Every boat's route is
checked as any route is (:func:`~usvmission.routing.check.check_route`, with its own vessel), and the boats'
tracks in space and time are parted by waits at the start (:func:`~usvmission.routing.deconflict.deconflict`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from usvmission.charts.chart import Chart
from usvmission.charts.reader import read_chart
from usvmission.errors import SpecError, TourError
from usvmission.grid.model import Model, ModelBuilder, build_for_points
from usvmission.planner import SURVEY_MARGIN_M, JoinedRoute, PlanResult, lay_survey
from usvmission.routing.anchor import checker_for
from usvmission.routing.check import CheckReport, check_route
from usvmission.routing.deconflict import Deconfliction, TimedTrack, deconflict
from usvmission.routing.exact import ExactWater, corridor_path
from usvmission.routing.leg_matrix import leg_distances_m, straight_ok
from usvmission.routing.network import Point, build_network
from usvmission.routing.route import route_turns
from usvmission.routing.sailed import SailParams
from usvmission.routing.survey import Survey
from usvmission.spec import BoatSpec, MissionSpec
from usvmission.tour.jobs import Job, Split, Visit, boat_time_s
from usvmission.tour.route_first import directions, split_sequence
from usvmission.tour.solve import Tour
from usvmission.tour.vrp import SplitParams, split_candidates
from usvmission.vessel import VesselProfile

FloatArray = npt.NDArray[np.float64]

#: Vessel keys where the fleet's shared model takes the largest of the boats' values (the water all can sail).
#: (The buoy clearance too, as each boat keeps it.)
STRICTEST = ("draft_m", "under_keel_m", "hazard_clearance_m", "air_draft_m", "air_draft_margin_m")


@dataclass(frozen=True)
class BoatPlan:
    """One boat's share: its jobs in order, its route and its time."""

    boat: BoatSpec
    #: Its tasks (names) and survey lines ((survey name, line number from 1), in sailing order).
    tasks: tuple[str, ...]
    lines: tuple[tuple[str, int], ...]
    line_length_m: float
    route: JoinedRoute
    #: Time from leaving its start to its last job's end (s), and the wait at its start that parts it from the others.
    duration_s: float
    wait_s: float
    check: CheckReport | None
    #: Whether it goes back to its start when done (it would otherwise hold nearer another boat than the separation).
    returns_to_start: bool = False

    @property
    def finish_s(self) -> float:
        """When it is done, counted from the fleet's start (s)."""
        return self.wait_s + self.duration_s


@dataclass(frozen=True)
class FleetPlan:
    """Everything a fleet plan produced."""

    spec: MissionSpec
    model: Model
    surveys: tuple[Survey, ...]
    boats: tuple[BoatPlan, ...]
    split: Split
    parted: Deconfliction
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def makespan_s(self) -> float:
        """When the last boat finishes, waits included (s)."""
        return max(b.finish_s for b in self.boats)

    def report(self) -> dict[str, object]:
        """The JSON report's ``fleet`` section."""
        return {
            "makespan_s": round(self.makespan_s, 1),
            "separation_m": self.spec.separation_m,
            "slack_s": self.spec.slack_s,
            "track_error_m": self.spec.track_error_m,
            "nearest_approach_m": round(self.parted.nearest_m, 1) if self.parted.pairs else None,
            "pairs": [{"boats": [p.a, p.b], "nearest_m": round(p.distance_m, 1), "at_s": round(p.t_s, 1)}
                      for p in self.parted.pairs],
            "split_s": round(self.split.time_s, 2),
            "boats": [{"name": b.boat.name, "sysid": b.boat.sysid, "tasks": list(b.tasks),
                       "survey_lines": [{"survey": s, "line": k} for s, k in b.lines],
                       "line_length_m": round(b.line_length_m, 1), "duration_s": round(b.duration_s, 1),
                       "wait_s": round(b.wait_s, 1), "returns_to_start": b.returns_to_start,
                       "speed_mps": b.boat.vessel.cruise_speed_mps,
                       "alarms": len(b.check.alarms) if b.check is not None else None} for b in self.boats],
        }


def fleet_vessel(spec: MissionSpec) -> VesselProfile:
    """The vessel of the fleet's shared model: the spec's, with the largest of the boats' :data:`STRICTEST` keys."""
    values: dict[str, Any] = {key: max(getattr(b.vessel, key) for b in spec.boats) for key in STRICTEST}
    values["buoy_clearance_m"] = max(b.vessel.buoy_keep_m for b in spec.boats)
    return replace(spec.vessel, **values)


def plan_fleet(spec: MissionSpec, progress: Callable[[str, int, int], None] | None = None,
               chart: Chart | None = None, builder: ModelBuilder | None = None,
               params: SplitParams = SplitParams()) -> FleetPlan:
    """
    Plan a fleet spec (one with ``[[boat]]`` tables) end to end.

    Raises
    ------
    SpecError
        The spec has no boats.
    ChartError, BlockedPointError, NoPathError
        A boat's start or a task point is off the chart, on land or in water that does not connect.
    TourError
        No boat can reach a task point or a survey line.
    """
    if not spec.boats:
        raise SpecError(f"{spec.source}: a fleet plan needs [[boat]] tables (name, lat, lon)")
    t0 = time.perf_counter()
    chart = chart or read_chart(spec.charts)
    vessel = fleet_vessel(spec)
    starts = [Point(b.name, b.lat_deg, b.lon_deg) for b in spec.boats]
    laid: dict[str, tuple[Survey, ...]] = {}

    def attempt(model: Model) -> object:
        laid["surveys"] = tuple(lay_survey(model, sv, None, spec) for sv in spec.surveys)
        return build_network(model, (*starts, *spec.tasks))  # every start and task anchored and connected

    corners = [c for sv in spec.surveys for c in sv.polygon_latlon]
    margin = SURVEY_MARGIN_M + vessel.hazard_clearance_m if spec.surveys and not spec.tasks else None
    model, _ = build_for_points(chart, vessel, spec.hex_side, [(p.lat_deg, p.lon_deg) for p in (*starts, *spec.tasks)]
                                + corners, attempt, spec.bbox, policy=spec.areas, builder=builder, margin_m=margin)
    water = model.exact
    if water is None:
        raise TourError("a fleet plan needs the model's metric plane (exact water)")
    surveys = laid["surveys"]
    t1 = time.perf_counter()
    # places: the boats' starts, the task points, then each line's two ends
    xy = [np.array(model.frame.to_xy(p.lon_deg, p.lat_deg), dtype=np.float64) for p in (*starts, *spec.tasks)]
    jobs: list[Job] = [Job(t.name, (len(starts) + k,), hold_s=t.dwell_s) for k, t in enumerate(spec.tasks)]
    line_of: list[tuple[int, int]] = []  # each line job: (survey, line)
    for s, sv in enumerate(surveys):
        for k, line in enumerate(sv.lines):
            if len(line) < 2:
                continue
            xy += [np.asarray(line[0], dtype=np.float64), np.asarray(line[-1], dtype=np.float64)]
            length = float(np.hypot(*np.diff(line, axis=0).T).sum())
            jobs.append(Job(f"{sv.name} line {k + 1}", (len(xy) - 2, len(xy) - 1), length_m=length))
            line_of.append((s, k))
    places = np.array(xy)
    ok = straight_ok(water, places)  # the matrix's straight legs, and the boats' legs sailed straight
    d = leg_distances_m(model, places, progress=(lambda k, n: progress("legs", k, n)) if progress else None,
                        straight=ok)
    t2 = time.perf_counter()
    speeds = [b.vessel.cruise_speed_mps for b in spec.boats]
    order = None if spec.tasks else list(range(len(jobs)))  # a survey alone: its lines in the order laid
    candidates = split_candidates(d, list(range(len(starts))), speeds, jobs, params, order=order)
    if line_of:  # and the survey in bands side by side, one a boat: boats that keep apart without waiting
        candidates = (*candidates, banded_split(d, speeds, jobs, surveys, line_of, len(spec.tasks)))
    t3 = time.perf_counter()
    best: tuple[tuple[bool, float], Split, Ways] | None = None
    for cand in candidates:  # the split whose boats, parted in time, finish first
        ways = part_ways(spec, water, places, lay_ways(spec, water, places, ok, jobs, surveys, line_of, cand))
        key = (bool(ways.parted.conflicts), max(w + t.end_s for w, t in zip(ways.parted.waits_s, ways.tracks)))
        if best is None or key < best[0]:
            best = (key, cand, ways)
    assert best is not None
    _, split, ways = best
    split = replace(split, time_s=t3 - t2)  # the whole search's time, whichever candidate won
    routes, tracks, parted, home, named = ways.routes, ways.tracks, ways.parted, ways.home, ways.named
    t4 = time.perf_counter()
    checker = checker_for(model)
    plans = []
    for b, ((pts, stops, lines), visits) in enumerate(zip(routes, named)):
        boat = spec.boats[b]
        lon, lat = model.frame.to_lonlat(pts[:, 0], pts[:, 1])
        lonlat = np.column_stack([lon, lat])
        route = JoinedRoute(lonlat, pts, stops, route_turns(model, checker, pts, lonlat), (), tuple(lines))
        bv = boat.vessel
        report = check_route(chart, bv, route.waypoints_latlon, policy=spec.areas, area=model.area,
                             sailed=SailParams(bv.cruise_speed_mps, bv.min_turn_radius_m, bv.arrived_radius_m))
        tasks = tuple(jobs[x.job].name for x in visits if not jobs[x.job].is_line)
        mine = [line_of[x.job - len(spec.tasks)] for x in visits if jobs[x.job].is_line]
        plans.append(BoatPlan(boat, tasks, tuple((surveys[s].name, k + 1) for s, k in mine),
                              sum(jobs[x.job].length_m for x in visits), route, tracks[b].end_s, parted.waits_s[b],
                              report, home[b]))
    t5 = time.perf_counter()
    timings = {"chart_and_grid": t1 - t0, "legs": t2 - t1, "split": t3 - t2, "routes": t4 - t3, "check": t5 - t4}
    return FleetPlan(spec, model, surveys, tuple(plans), split, parted, timings)


def banded_split(d: FloatArray, speeds: list[float], jobs: list[Job], surveys: tuple[Survey, ...],
                 line_of: list[tuple[int, int]], first_line: int) -> Split:
    """
    Each boat a band of neighbouring survey lines (and the task points where the cut puts them): every job in the
    order of the lines across each survey (tasks first), cut into one stretch a boat by the least latest finish
    (:func:`~usvmission.tour.route_first.split_sequence`); each boat then sails its band's lines in the order the
    survey laid them (its turns kept), each line in the direction that sails least. Boats on interleaved lines
    must wait for each other; boats in bands meet only at a band's edge.
    """
    across: dict[int, float] = {}
    for j, (s, k) in enumerate(line_of):
        lines = surveys[s].lines
        first = np.asarray(lines[0], dtype=np.float64)
        along = first[-1] - first[0]
        normal = np.array([-along[1], along[0]]) / max(float(np.hypot(*along)), 1e-9)
        across[first_line + j] = float(np.mean(np.asarray(lines[k], dtype=np.float64), axis=0) @ normal)
    sequence = list(range(first_line)) + sorted(across, key=lambda j: (line_of[j - first_line][0], across[j]))
    starts = list(range(len(speeds)))
    bands = split_sequence(d, starts, speeds, jobs, sequence)
    visits = tuple(tuple(directions(d, b, jobs, sorted(v.job for v in band))) for b, band in enumerate(bands))
    timed = [boat_time_s(d, b, v, jobs, sp) for b, v, sp in zip(starts, visits, speeds)]
    return Split(visits, tuple(t for t, _ in timed), tuple(m for _, m in timed), 0.0)


#: One boat's way: its points (metric), its stops (index -> task point) and its lines (first, last index, survey).
Route = tuple[FloatArray, dict[int, Point], list[tuple[int, int, int]]]


@dataclass(frozen=True)
class Ways:
    """Each boat's way for one split: its points, stops and lines, its holds, its visits; parted: tracks and waits."""

    routes: tuple[Route, ...]
    holds_s: tuple[dict[int, float], ...]
    named: tuple[tuple[Visit, ...], ...]
    tracks: tuple[TimedTrack, ...] = ()
    parted: Deconfliction = Deconfliction((), (), 0.0)
    home: tuple[bool, ...] = ()


def lay_ways(spec: MissionSpec, water: ExactWater, places: FloatArray, ok: npt.NDArray[np.bool_], jobs: list[Job],
             surveys: tuple[Survey, ...], line_of: list[tuple[int, int]], split: Split) -> Ways:
    """
    Each boat's way through its visits: the straight leg where it keeps the clearance, else the shortest way
    through the water; each line sailed whole.

    Raises
    ------
    TourError
        A boat has no way through the water to a job.
    """
    routes: list[Route] = []
    holds: list[dict[int, float]] = []
    for b, visits in enumerate(split.visits):
        path: list[FloatArray] = []

        def add(p: FloatArray) -> int:
            """Append a point (not one repeated straight after itself); its index."""
            if not path or float(np.hypot(*(p - path[-1]))) > 1e-6:
                path.append(np.asarray(p, dtype=np.float64))
            return len(path) - 1

        add(places[b])
        stops: dict[int, Point] = {0: Point(spec.boats[b].name, spec.boats[b].lat_deg, spec.boats[b].lon_deg)}
        lines: list[tuple[int, int, int]] = []
        here = b
        for v in visits:
            entry, exit_ = v.places(jobs)
            if not ok[here, entry]:
                way = corridor_path(water, places[here], places[entry])
                if way is None:
                    raise TourError(f"boat {spec.boats[b].name!r}: no way through the water to {jobs[v.job].name!r}")
                for p in way[1:-1]:
                    add(p)
            if jobs[v.job].is_line:
                s, k = line_of[v.job - len(spec.tasks)]
                line = np.asarray(surveys[s].lines[k], dtype=np.float64)
                line = line if v.entry == 0 else line[::-1]
                first = add(line[0])
                for p in line[1:]:
                    last = add(p)
                lines.append((first, last, s))
            else:
                stops[add(places[entry])] = spec.tasks[v.job]
            here = exit_
        routes.append((np.array(path), stops, lines))
        holds.append({k: p.dwell_s for k, p in stops.items() if k > 0 and p.dwell_s > 0})
    return Ways(tuple(routes), tuple(holds), split.visits)


def part_ways(spec: MissionSpec, water: ExactWater, places: FloatArray, ways: Ways) -> Ways:
    """
    The boats' tracks in time parted by waits at their starts (:func:`~usvmission.routing.deconflict.deconflict`);
    a boat done too near another's way goes back to its start instead of holding there.
    """
    routes = list(ways.routes)
    home = [False] * len(routes)
    tried: set[int] = set()
    while True:
        tracks = tuple(TimedTrack.sailed(boat.name, pts, boat.vessel.cruise_speed_mps, holds)
                       for boat, (pts, _, _), holds in zip(spec.boats, routes, ways.holds_s))
        # apart by the separation though each is off its line by the track error and off its time by the slack
        parted = deconflict(tracks, spec.separation_m + 2 * spec.track_error_m, slack_s=spec.slack_s)
        names = [b.name for b in spec.boats]
        done_near = {k for p in parted.conflicts for k in (names.index(p.a), names.index(p.b))
                     if k not in tried and p.t_s >= tracks[k].end_s + parted.waits_s[k] - 1e-6}
        if not done_near:
            return replace(ways, routes=tuple(routes), tracks=tracks, parted=parted, home=tuple(home))
        for k in done_near:
            tried.add(k)
            pts, stops, lines = routes[k]
            back = [places[k]] if ok_leg(water, pts[-1], places[k]) else corridor_path(water, pts[-1], places[k])
            if back is None:
                continue
            routes[k] = (np.vstack([pts, np.asarray(back, dtype=np.float64)[1 if len(back) > 1 else 0:]]), stops, lines)
            home[k] = True


def ok_leg(water: ExactWater, p: FloatArray, q: FloatArray) -> bool:
    """Whether the straight leg keeps the clearance (a leg of no length always does)."""
    return float(np.hypot(*(q - p))) < 1e-6 or water.leg_ok(p, q)


def boat_result(fleet: FleetPlan, k: int) -> PlanResult:
    """
    Boat ``k``'s share as a plan of its own, for the exporter: the spec with its start, vessel and tasks, its
    route, the fleet's model and surveys (its lines are among theirs).
    """
    boat = fleet.boats[k]
    tasks = tuple(t for t in fleet.spec.tasks if t.name in set(boat.tasks))
    start = Point(boat.boat.name, boat.boat.lat_deg, boat.boat.lon_deg, boat.wait_s)  # its wait: a hold at its start
    spec = replace(fleet.spec, name=f"{fleet.spec.name}-{boat.boat.name}", start=start, vessel=boat.boat.vessel,
                   tasks=tasks, goal=None, boats=(), start_at_survey=False)
    network = build_network(fleet.model, (start, *tasks))
    tour = Tour(tuple(range(len(network.points))), boat.route.distance_nmi, "fleet", fleet.split.time_s)
    return PlanResult(spec, fleet.model, network, tour, boat.route, None, dict(fleet.timings_s), boat.check,
                      fleet.surveys)
