"""
The whole planning job: spec -> model -> cost network -> order -> joined route.

``plan(spec)`` returns a :class:`PlanResult` bundling every stage's value, with the route checked
against the chart as any hand-drawn route would be (:func:`~usvmission.routing.check.check_route`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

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
from usvmission.routing.survey import Survey, SurveyParams, plan_survey
from usvmission.spec import MissionSpec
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

    @property
    def order_names(self) -> list[str]:
        """Visiting order by point name."""
        return self.tour.names(self.network.names)


def join_legs(model: Model, network: CostNetwork, order: tuple[int, ...],
              surveys: dict[int, tuple[Survey, int]] | None = None) -> JoinedRoute:
    """
    Join the legs of a visiting order, with turns at the joins too.

    ``surveys`` maps a survey's entry point (its first line's start) to the survey and its exit point (its last
    line's end): where the order goes from the one to the other, the survey's own path is sailed, line by line.
    """
    surveys = surveys or {}
    first = network.routes[(order[0], order[1])]  # the start is never a survey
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

    Raises
    ------
    ChartError, BlockedPointError, NoPathError, TourError
    SpecError
        The start is ``from_vehicle`` and its position was not read (``MissionSpec.from_position``).
    """
    if not spec.start_known:
        raise SpecError(f"{spec.source}: [start] is from_vehicle ({spec.start_from_vehicle}): plan it with "
                        "`usvmission plan SPEC`, which reads the vehicle's position first")
    t0 = time.perf_counter()
    chart = chart or read_chart(spec.charts)
    t1 = time.perf_counter()
    preload(QUERY_KERNELS + TOUR_KERNELS)  # from numba's cache, on a thread, while the models are built
    net_progress = (lambda k, n: progress("network", k, n)) if progress else None
    stage: dict[str, float] = {}

    laid: dict[str, tuple[Survey, ...]] = {}

    def attempt(model: Model) -> CostNetwork:
        stage["network"] = time.perf_counter()
        surveys = tuple(plan_survey(model, sv.name, sv.area_latlon,
                                    SurveyParams(sv.line_spacing_m, sv.heading_deg, sv.swath_angle_deg, sv.overlap,
                                                 sv.lead_in_m, sv.run_out_m, sv.cross_spacing_m))
                        for sv in spec.surveys)
        laid["surveys"] = surveys
        # each survey is entered where its first line starts and left where its last one ends
        entries = [_path_point(model, sv.path_xy[0], sv.name) for sv in surveys]
        exits = [_path_point(model, sv.path_xy[-1], f"{sv.name} (end)") for sv in surveys]
        return build_network(model, (spec.start, *spec.tasks, *entries, *exits, spec.goal), progress=net_progress)

    corners = [c for sv in spec.surveys for c in sv.polygon_latlon]
    model, network = build_for_points(chart, spec.vessel, spec.hex_side,
                                      [(p.lat_deg, p.lon_deg) for p in spec.points] + corners,
                                      attempt, spec.bbox, policy=spec.areas, builder=builder)
    surveys = laid["surveys"]
    t2 = stage["network"]
    t3 = time.perf_counter()
    full = network.distance_nmi if spec.cost == "distance" else network.sailing_cost
    first = 1 + len(spec.tasks)
    entries = list(range(first, first + len(surveys)))
    exits = list(range(first + len(surveys), first + 2 * len(surveys)))
    matrix, nodes = survey_order(full, entries, exits)
    goal = len(nodes) - 1
    tour = _in_network(solve_tour(matrix, 0, goal, TourParams(solver=spec.solver), spec.seed), nodes,  # type: ignore[arg-type]
                       dict(zip(entries, exits)))
    aco = tour if tour.solver == "aco" else None
    if aco is None and len(nodes) <= 60:  # the paper's colony too, for comparison and Figure 15
        aco = solve_tour(matrix, 0, goal, TourParams(solver="aco", aco=AcoParams()), spec.seed)
    t4 = time.perf_counter()
    route = join_legs(model, network, tour.order, {e: (sv, x) for e, x, sv in zip(entries, exits, surveys)})
    t5 = time.perf_counter()
    v = spec.vessel  # each turn judged as sailed, as `check` judges the written mission
    report = check_route(chart, v, route.waypoints_latlon, policy=spec.areas, area=model.area,
                         sailed=SailParams(v.cruise_speed_mps, v.min_turn_radius_m, v.arrived_radius_m))
    t6 = time.perf_counter()
    timings = {"chart": t1 - t0, "grid": t2 - t1, "network": t3 - t2, "tour": t4 - t3, "join": t5 - t4, "check": t6 - t5}
    return PlanResult(spec, model, network, tour, route, aco, timings, report, surveys)


def _path_point(model: Model, xy: FloatArray, name: str) -> Point:
    """A point of the model's plane as a named network point."""
    lon, lat = model.frame.to_lonlat(xy[0], xy[1])
    return Point(name, float(lat), float(lon))


def _in_network(tour: Tour, nodes: list[int], exits: dict[int, int]) -> Tour:
    """A tour over :func:`survey_order`'s nodes as network points, each survey's exit after its entry."""
    order: list[int] = []
    for k in tour.order:
        order.append(nodes[k])
        if nodes[k] in exits:
            order.append(exits[nodes[k]])
    return replace(tour, order=tuple(order))


def hazards_near(result: PlanResult) -> int:
    """Unnavigable cells within one cell of the joined route."""
    return potential_hazards(result.model.env, result.route.xy)
