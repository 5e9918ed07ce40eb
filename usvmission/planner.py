"""
The whole planning job: spec -> model -> cost network -> order -> joined route.

``plan(spec)`` returns a :class:`PlanResult` bundling every stage's value, with the route checked
against the chart as any hand-drawn route would be (:func:`~usvmission.routing.check.check_route`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from usvmission.charts.chart import Chart
from usvmission.charts.reader import read_chart
from usvmission.errors import SpecError
from usvmission.geo import METRES_PER_NMI, geodesic_length_m
from usvmission.grid.model import Model, ModelBuilder, build_for_points
from usvmission.routing.anchor import checker_for
from usvmission.routing.check import CheckReport, check_route
from usvmission.routing.network import CostNetwork, Point, build_network
from usvmission.routing.route import (
    Route,
    RouteTurn,
    plan_route,
    potential_hazards,
    route_turns,
)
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
              surveys: dict[int, Survey] | None = None) -> JoinedRoute:
    """
    Join the legs of a visiting order, with turns at the joins too.

    A survey (``surveys``: by point index) is entered at its point, sailed line by line, and left from its
    last line's end by a route planned from there to the next point.
    """
    surveys = surveys or {}
    legs = []
    for a, b in zip(order[:-1], order[1:]):
        if a in surveys:
            end = surveys[a].path_xy[-1]
            lon, lat = model.frame.to_lonlat(end[0], end[1])
            nxt = network.points[b]
            legs.append(plan_route(model, (float(lat), float(lon)), (nxt.lat_deg, nxt.lon_deg),
                                   names=(f"{network.points[a].name} (end)", nxt.name)))
        else:
            legs.append(network.routes[(a, b)])
    xy_parts = [legs[0].xy[:1]]
    ll_parts = [legs[0].lonlat[:1]]
    stops = {0: network.points[order[0]]}
    count = 1
    for leg, b in zip(legs, order[1:]):
        xy_parts.append(leg.xy[1:])
        ll_parts.append(leg.lonlat[1:])
        count += len(leg.xy) - 1
        stops[count - 1] = network.points[b]
        if b in surveys:  # the survey's own path from its entry (this stop) to its last line's end
            path = surveys[b].path_xy[1:]
            lon, lat = model.frame.to_lonlat(path[:, 0], path[:, 1])
            xy_parts.append(path)
            ll_parts.append(np.column_stack([lon, lat]))
            count += len(path)
    xy = np.concatenate(xy_parts)
    lonlat = np.concatenate(ll_parts)
    turns = route_turns(model, checker_for(model), xy, lonlat)
    return JoinedRoute(lonlat, xy, stops, turns, tuple(legs))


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
    net_progress = (lambda k, n: progress("network", k, n)) if progress else None
    stage: dict[str, float] = {}

    laid: dict[str, tuple[Survey, ...]] = {}

    def attempt(model: Model) -> CostNetwork:
        stage["network"] = time.perf_counter()
        surveys = tuple(plan_survey(model, sv.name, list(sv.polygon_latlon),
                                    SurveyParams(sv.line_spacing_m, sv.heading_deg, sv.swath_angle_deg, sv.overlap,
                                                 sv.lead_in_m))
                        for sv in spec.surveys)
        laid["surveys"] = surveys
        entries = []
        for sv in surveys:  # each survey is a point of the tour: where its first line starts
            lon, lat = model.frame.to_lonlat(sv.path_xy[0, 0], sv.path_xy[0, 1])
            entries.append(Point(sv.name, float(lat), float(lon)))
        return build_network(model, (spec.start, *spec.tasks, *entries, spec.goal), progress=net_progress)

    corners = [c for sv in spec.surveys for c in sv.polygon_latlon]
    model, network = build_for_points(chart, spec.vessel, spec.hex_side,
                                      [(p.lat_deg, p.lon_deg) for p in spec.points] + corners,
                                      attempt, spec.bbox, policy=spec.areas, builder=builder)
    surveys = laid["surveys"]
    t2 = stage["network"]
    t3 = time.perf_counter()
    matrix = network.distance_nmi if spec.cost == "distance" else network.sailing_cost
    goal = len(network.points) - 1
    tour = solve_tour(matrix, 0, goal, TourParams(solver=spec.solver), spec.seed)  # type: ignore[arg-type]
    aco = tour if tour.solver == "aco" else None
    if aco is None and len(network.points) <= 60:  # the paper's colony too, for comparison and Figure 15
        aco = solve_tour(matrix, 0, goal, TourParams(solver="aco", aco=AcoParams()), spec.seed)
    t4 = time.perf_counter()
    first = 1 + len(spec.tasks)
    route = join_legs(model, network, tour.order, {first + k: sv for k, sv in enumerate(surveys)})
    t5 = time.perf_counter()
    report = check_route(chart, spec.vessel, route.waypoints_latlon, policy=spec.areas, area=model.area)
    t6 = time.perf_counter()
    timings = {"chart": t1 - t0, "grid": t2 - t1, "network": t3 - t2, "tour": t4 - t3, "join": t5 - t4, "check": t6 - t5}
    return PlanResult(spec, model, network, tour, route, aco, timings, report, surveys)


def hazards_near(result: PlanResult) -> int:
    """Unnavigable cells within one cell of the joined route."""
    return potential_hazards(result.model.env, result.route.xy)
