"""
The whole planning job: spec -> model -> cost network -> order -> joined route.

``plan(spec)`` returns a :class:`PlanResult` bundling every stage's value, with the route checked
against the chart as any hand-drawn route would be (:func:`~usvmission.routing.check.check_route`).
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.charts.chart import Chart
from usvmission.charts.reader import read_chart
from usvmission.errors import SpecError
from usvmission.geo import METRES_PER_NMI, geodesic_length_m
from usvmission.grid.model import Model, ModelBuilder, build_for_points
from usvmission.kernels import QUERY_KERNELS, TOUR_KERNELS, preload
from usvmission.routing.anchor import checker_for
from usvmission.routing.check import CheckReport, check_route
from usvmission.routing.network import CostNetwork, Point, build_network
from usvmission.routing.route import (
    Route,
    RouteTurn,
    potential_hazards,
    route_turns,
)
from usvmission.routing.sailed import SailParams
from usvmission.routing.survey import Survey, SurveyError, SurveyParams, plan_survey
from usvmission.spec import MissionSpec, SurveySpec
from usvmission.tour.aco import AcoParams
from usvmission.tour.solve import Tour, TourParams, solve_tour

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class JoinedRoute:
    """The legs in visiting order joined into one route."""

    lonlat: FloatArray
    xy: FloatArray
    stops: dict[int, Point]
    turns: tuple[RouteTurn, ...]
    legs: tuple[Route, ...]
    #: Survey lines: (first waypoint index, last waypoint index, survey's place in the spec).
    lines: tuple[tuple[int, int, int], ...] = ()

    @property
    def distance_nmi(self) -> float:
        """Geodesic length in nautical miles."""
        return geodesic_length_m(self.lonlat[:, 0], self.lonlat[:, 1]) / METRES_PER_NMI

    @property
    def waypoints_latlon(self) -> list[tuple[float, float]]:
        """(lat, lon) of every waypoint."""
        return [(float(lat), float(lon)) for lon, lat in self.lonlat]


@dataclass(frozen=True)
class PlanResult:
    """Everything a plan produced."""

    spec: MissionSpec
    model: Model
    network: CostNetwork
    tour: Tour
    route: JoinedRoute
    aco: Tour | None
    timings_s: dict[str, float] = field(default_factory=dict)
    check: CheckReport | None = None
    surveys: tuple[Survey, ...] = ()
    #: With a ``[tide]``: the station, datum, the voyage's span and the water added to every charted depth.
    tide: dict[str, object] | None = None

    @property
    def order_names(self) -> list[str]:
        """Visiting order by point name."""
        return self.tour.names(self.network.names)

    @property
    def duration_s(self) -> float:
        """
        The whole mission's time at the cruise speed: its length (over the ground in the spec's current), each
        point's hold, each survey's line-end turns.
        """
        v = self.spec.vessel
        holds = sum(p.dwell_s for p in self.route.stops.values())
        survey_turns = sum(sv.duration_s - (sv.line_length_m + sv.transit_m) / v.cruise_speed_mps for sv in self.surveys)
        if self.spec.current is None:
            return self.route.distance_nmi * METRES_PER_NMI / v.cruise_speed_mps + holds + survey_turns
        times = self.leg_times_s()
        last = max(self.route.stops)
        return times[-1][1] - times[0][0] + self.route.stops[last].dwell_s + survey_turns

    def leg_times_s(self) -> list[tuple[float, float]]:
        """Each leg's start and end (s), as :meth:`_leg_times` computes them once."""
        return list(self._leg_times)

    @functools.cached_property
    def _leg_times(self) -> tuple[tuple[float, float], ...]:
        """
        Each leg's start and end (s), from the departure (the spec's, else 0), over the ground in the spec's current
        (still water without one), holds included.

        Raises
        ------
        CurrentError
            A leg the current makes unsailable, or a place or time the current file does not cover.
        """
        from usvmission.tide.current import sail_times_s

        current = self.spec.current
        if current is not None and len(current.times_s) > 1 and self.spec.depart_s is None:
            from usvmission.errors import CurrentError

            raise CurrentError(f"the current file {current.name} changes with time: give the departure "
                               "(--depart or [tide] depart)")
        holds = {k: p.dwell_s for k, p in self.route.stops.items() if k > 0}
        return tuple(sail_times_s(self.route.waypoints_latlon, self.spec.depart_s or 0.0,
                                  self.spec.vessel.cruise_speed_mps, current, holds))


def join_legs(model: Model, network: CostNetwork, order: tuple[int, ...],
              surveys: dict[int, tuple[Survey, int]] | None = None) -> JoinedRoute:
    """
    Join the legs of a visiting order, with turns at the joins too.

    ``surveys`` maps a survey's entry point (its first line's start) to the survey and its exit point (its last
    line's end): where the order goes from the one to the other, the survey's own path is sailed, line by line.
    """
    surveys = surveys or {}
    first = network.routes[(order[0], order[1])]  # (its first point is the start's, a survey's entry or not)
    xy_parts: list[FloatArray] = [first.xy[:1]]
    ll_parts: list[FloatArray] = [first.lonlat[:1]]
    legs: list[Route] = []
    lines: list[tuple[int, int, int]] = []
    stops = {0: network.points[order[0]]}
    count = 1
    for a, b in zip(order[:-1], order[1:]):
        if a in surveys and surveys[a][1] == b:  # the survey's path from its entry to its last line's end
            survey = surveys[a][0]
            k = list(surveys).index(a)
            lines.extend((count - 1 + s, count - 1 + e, k) for s, e in survey.line_points)
            path = survey.path_xy[1:]
            lon, lat = model.frame.to_lonlat(path[:, 0], path[:, 1])
            part_xy, part_ll = path, np.column_stack([lon, lat])
        else:
            leg = network.routes[(a, b)]
            legs.append(leg)
            part_xy, part_ll = leg.xy[1:], leg.lonlat[1:]
        xy_parts.append(part_xy)
        ll_parts.append(part_ll)
        count += len(part_xy)
        stops[count - 1] = network.points[b]
    xy = np.concatenate(xy_parts)
    lonlat = np.concatenate(ll_parts)
    turns = route_turns(model, checker_for(model), xy, lonlat)
    return JoinedRoute(lonlat, xy, stops, turns, tuple(legs), tuple(lines))


def survey_order(matrix: FloatArray, entries: list[int], exits: list[int]) -> tuple[FloatArray, list[int]]:
    """
    The tour's matrix with each survey one node: entered at its first line's start, left from its last line's
    end (its row is its exit's, its column its entry's), and the network points each node stands for.
    """
    out_of = dict(zip(entries, exits))
    keep = [k for k in range(len(matrix)) if k not in set(exits)]
    rows = [out_of.get(k, k) for k in keep]
    return np.asarray(matrix[np.ix_(rows, keep)], dtype=np.float64), keep


def plan(spec: MissionSpec, progress: Callable[[str, int, int], None] | None = None,
         chart: Chart | None = None, builder: ModelBuilder | None = None) -> PlanResult:
    """
    Plan a mission spec end to end.

    The grid covers the spec's ``bbox``, or else the points' box with a margin grown until every
    point can be reached (:func:`~usvmission.grid.model.build_for_points`). ``chart`` is the spec's
    charts already read (else they are read here); ``builder`` builds the models (a disk cache, say).

    With a ``[tide]`` every charted depth has the lowest water of the voyage added (from the departure to the
    mission's end at its cruise speed: planned again, at most twice, where the voyage outlasts the span assumed).

    Raises
    ------
    ChartError, BlockedPointError, NoPathError, TourError
    SpecError
        The start is ``from_vehicle`` and its position was not read (``MissionSpec.from_position``), or the spec is
        a fleet's (``[[boat]]`` tables: :func:`usvmission.fleet.plan_fleet`).
    TideError
        The tide file is unreadable, on another datum than the chart's, or does not cover the voyage.
    """
    if spec.boats:
        raise SpecError(f"{spec.source}: a fleet spec ([[boat]] tables) is planned a boat at a time by `usvmission plan` "
                        "(usvmission.fleet.plan_fleet), which writes each boat's NAME-BOAT.plan: upload those")
    if not spec.start_known and not spec.start_at_survey:
        raise SpecError(f"{spec.source}: [start] is from_vehicle ({spec.start_from_vehicle}): plan it with "
                        "`usvmission plan SPEC`, which reads the vehicle's position first")
    t0 = time.perf_counter()
    chart = chart or read_chart(spec.charts)
    if spec.tide_file is None or spec.depart_s is None:
        return _plan(spec, progress, chart, builder, t0)
    from usvmission.routing.tidal import tide_vessel, voyage_tide
    from usvmission.tide.clock import chart_clock
    from usvmission.tide.source import read_tide

    clock = chart_clock(read_tide(spec.tide_file), chart.cells)
    depart = spec.depart_s
    span = FIRST_TIDE_SPAN_S
    for _ in range(3):
        vessel = tide_vessel(spec.vessel, clock, depart, depart + span)
        result = _plan(replace(spec, vessel=vessel), progress, chart, builder, t0)
        if result.duration_s <= span:
            break
        span = 1.1 * result.duration_s
    return replace(result, tide=voyage_tide(clock, depart, span, result.duration_s, vessel))


def lay_survey(model: Model, sv: SurveySpec, hint: tuple[float, float] | None, spec: MissionSpec,
               progress: Callable[[str, int, int], None] | None = None) -> Survey:
    """
    One survey's lines; with a current and the heading left to the planner, laid both at the heading of fewest
    lines and across the current, and the one sailed sooner over the ground kept (``current_choice`` says both).
    """
    params = SurveyParams(sv.line_spacing_m, sv.heading_deg, sv.swath_angle_deg, sv.overlap, sv.lead_in_m,
                          sv.run_out_m, sv.cross_spacing_m, sv.perimeter)
    laid = plan_survey(model, sv.name, sv.area_latlon, params, hint,
                       (lambda k, n: progress(f"survey {sv.name}", k, n)) if progress else None)
    current = spec.current
    if current is None or sv.heading_deg is not None:
        return laid
    lon, lat = model.frame.to_lonlat(*np.mean(laid.path_xy, axis=0))
    east, north = current.at(float(lat), float(lon), spec.depart_s or 0.0)
    if math.hypot(east, north) < 1e-6:
        return laid
    across = (math.degrees(math.atan2(east, north)) + 90.0) % 180.0
    other = plan_survey(model, sv.name, sv.area_latlon, replace(params, heading_deg=across), hint)
    timed = [(s, _survey_time_s(model, s, spec)) for s in (laid, other)]
    # across the current where it is sooner and covers as much (to half a percent)
    best = other if timed[1][1] < timed[0][1] and other.coverage >= laid.coverage - COVERAGE_GIVE else laid
    choice: dict[str, object] = {"fewest_lines_heading_deg": round(laid.heading_deg, 1), "fewest_lines_s": round(timed[0][1], 1),
              "across_current_heading_deg": round(across, 1), "across_current_s": round(timed[1][1], 1),
              "kept": "across the current" if best is other else "fewest lines",
              "coverage": [round(laid.coverage, 4), round(other.coverage, 4)]}
    return replace(best, current_choice=choice)


#: How much less coverage (a share) a heading across the current may give for the time it saves.
COVERAGE_GIVE = 0.005


def _survey_time_s(model: Model, survey: Survey, spec: MissionSpec) -> float:
    """A survey's path sailed over the ground in the spec's current, its line-end turns included."""
    from usvmission.tide.current import sail_times_s

    v = spec.vessel
    lon, lat = model.frame.to_lonlat(survey.path_xy[:, 0], survey.path_xy[:, 1])
    times = sail_times_s(list(zip(lat.tolist(), lon.tolist())), spec.depart_s or 0.0, v.cruise_speed_mps, spec.current)
    turns = survey.duration_s - (survey.line_length_m + survey.cross_line_m + survey.transit_m) / v.cruise_speed_mps
    return (times[-1][1] - times[0][0] if times else 0.0) + turns


#: The voyage first assumed (s) when a tide is given: the plan is made again where it is longer.
FIRST_TIDE_SPAN_S = 3600.0


def _plan(spec: MissionSpec, progress: Callable[[str, int, int], None] | None, chart: Chart,
          builder: ModelBuilder | None, t0: float) -> PlanResult:
    """:func:`plan` at the spec's vessel as it is (its tide already on it)."""
    _survey_on_charts(chart, spec)
    t1 = time.perf_counter()
    preload(QUERY_KERNELS + TOUR_KERNELS)  # from numba's cache, on a thread, while the models are built
    net_progress = (lambda k, n: progress("network", k, n)) if progress else None
    stage: dict[str, float] = {}
    # one survey straight from the start: its lines are ordered from the side the boat comes from
    hint = (spec.start.lat_deg, spec.start.lon_deg) if spec.start_known and len(spec.surveys) == 1 and not spec.tasks \
        else None
    nodes = _Nodes(len(spec.tasks), len(spec.surveys), spec.start_at_survey)
    laid: dict[str, tuple[Survey, ...]] = {}

    def attempt(model: Model) -> CostNetwork:
        stage["network"] = time.perf_counter()
        surveys = tuple(lay_survey(model, sv, hint, spec, progress).from_entry()  # the way there is the network's to route
                        for sv in spec.surveys)
        laid["surveys"] = surveys
        # each survey is entered where its first line starts and left where its last one ends
        entries = [_path_point(model, sv.path_xy[0], sv.name) for sv in surveys]
        exits = [_path_point(model, sv.path_xy[-1], f"{sv.name} (end)") for sv in surveys]
        start = replace(entries[0], name=spec.start.name) if spec.start_at_survey else spec.start
        points = (start, *spec.tasks, *entries[1 if spec.start_at_survey else 0:], *exits,
                  *(() if spec.goal is None else (spec.goal,)))
        return build_network(model, points, progress=net_progress)

    corners = [c for sv in spec.surveys for c in sv.polygon_latlon]
    margin = SURVEY_MARGIN_M + spec.vessel.hazard_clearance_m if spec.surveys and not spec.tasks else None
    model, network = build_for_points(chart, spec.vessel, spec.hex_side,
                                      [(p.lat_deg, p.lon_deg) for p in spec.points] + corners,
                                      attempt, spec.bbox, policy=spec.areas, builder=builder, margin_m=margin)
    surveys = laid["surveys"]
    t2 = stage["network"]
    t3 = time.perf_counter()
    full = network.distance_nmi if spec.cost == "distance" else network.sailing_cost
    matrix, kept = survey_order(full, nodes.entries, nodes.exits)
    goal = len(kept) - 1
    if spec.goal is None:  # an open end: a virtual goal every node reaches at no cost
        matrix = np.pad(matrix, ((0, 1), (0, 1)))
        goal = len(kept)
    exits = dict(zip(nodes.entries, nodes.exits))
    tour = _in_network(solve_tour(matrix, 0, goal, TourParams(solver=spec.solver), spec.seed), kept, exits)  # type: ignore[arg-type]
    aco = tour if tour.solver == "aco" else None
    if aco is None and 4 <= len(matrix) <= 61:  # the paper's colony too, for comparison and Figure 15 (given a choice)
        aco = _in_network(solve_tour(matrix, 0, goal, TourParams(solver="aco", aco=AcoParams()), spec.seed), kept,
                          exits)
    t4 = time.perf_counter()
    route = join_legs(model, network, tour.order, {e: (sv, x) for e, x, sv in zip(nodes.entries, nodes.exits, surveys)})
    t5 = time.perf_counter()
    v = spec.vessel  # each turn judged as sailed, as `check` judges the written mission
    report = check_route(chart, v, route.waypoints_latlon, policy=spec.areas, area=model.area,
                         sailed=SailParams(v.cruise_speed_mps, v.min_turn_radius_m, v.arrived_radius_m))
    t6 = time.perf_counter()
    timings = {"chart": t1 - t0, "grid": t2 - t1, "network": t3 - t2, "tour": t4 - t3, "join": t5 - t4, "check": t6 - t5}
    return PlanResult(spec, model, network, tour, route, aco, timings, report, surveys)


#: Margin (m) of the model round a mission of surveys alone, beyond the clearance, so transits may go round
#: what is near (it grows, as every margin does, where no way is found).
SURVEY_MARGIN_M = 600.0


@dataclass(frozen=True)
class _Nodes:
    """Where the surveys' entries and exits are among the network's points (start, tasks, entries, exits, goal)."""

    tasks: int
    surveys: int
    start_at_survey: bool

    @property
    def entries(self) -> list[int]:
        first = 1 + self.tasks
        rest = list(range(first, first + self.surveys - (1 if self.start_at_survey else 0)))
        return [0, *rest] if self.start_at_survey else rest

    @property
    def exits(self) -> list[int]:
        first = 1 + self.tasks + self.surveys - (1 if self.start_at_survey else 0)
        return list(range(first, first + self.surveys))


def _survey_on_charts(chart: Chart, spec: MissionSpec) -> None:
    """Refuse, before any model is built, a survey whose area lies wholly off the charts."""
    coverage = chart.coverage()
    for sv in spec.surveys:
        lats, lons = zip(*sv.polygon_latlon) if sv.polygon_latlon else ((), ())
        if lats and not shapely.intersects(coverage, shapely.box(min(lons), min(lats), max(lons), max(lats))):
            raise SurveyError(f"survey {sv.name!r}: the polygon lies outside the charts' coverage")


def _path_point(model: Model, xy: FloatArray, name: str) -> Point:
    """A point of the model's plane as a named network point."""
    lon, lat = model.frame.to_lonlat(xy[0], xy[1])
    return Point(name, float(lat), float(lon))


def _in_network(tour: Tour, nodes: list[int], exits: dict[int, int]) -> Tour:
    """
    A tour over :func:`survey_order`'s nodes as network points, each survey's exit after its entry; a virtual
    goal (an open end, numbered past the nodes) is left out.
    """
    order: list[int] = []
    for k in tour.order:
        if k >= len(nodes):
            continue
        order.append(nodes[k])
        if nodes[k] in exits:
            order.append(exits[nodes[k]])
    return replace(tour, order=tuple(order))


def hazards_near(result: PlanResult) -> int:
    """Unnavigable cells within one cell of the joined route."""
    return potential_hazards(result.model.env, result.route.xy)
