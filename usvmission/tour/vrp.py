"""
Sharing the jobs of one mission among several boats so that the last one finishes as early as possible (the
makespan): OR-Tools' vehicle-routing solver, the only module that imports it.

A job is a task point (visited once, held there ``service_s``) or a survey line (sailed whole in either direction:
two nodes in one disjunction, exactly one of them visited). Each boat starts at its own place and ends where its
last job does. The solver's time dimension is the boat's clock (travel at its own speed plus each job's time); its
global span cost makes it minimise the latest finish, and the arc cost (metres) breaks ties by the distance sailed.

Why OR-Tools and not PyVRP: the makespan is OR-Tools' global span cost directly, and its disjunctions take a line's
two directions as one job; PyVRP minimises the total and would take a makespan only by bisecting a duration limit.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from usvmission.errors import TourError
from usvmission.tour.jobs import Job, Split, Visit, boat_time_s
from usvmission.tour.route_first import nearest_order, split_sequence

FloatArray = npt.NDArray[np.float64]

#: The solver works in whole units: seconds times this, metres times this.
SCALE = 10
#: Neighbourhoods OR-Tools leaves off by default that a min-max split needs: on small instances with them off the
#: search stopped 3-8 % above the brute-force makespan (a line turned round is a swap of a disjunction's nodes).
LNS_OPERATORS = ("use_extended_swap_active", "use_relocate_and_make_active", "use_exchange_and_make_active")
#: Weight of the latest finish against the metres sailed (per unit of each).
SPAN_WEIGHT = 1000


@dataclass(frozen=True)
class SplitParams:
    """
    How long the solver searches.

    Parameters
    ----------
    time_limit_s
        The whole search's time: half of it from OR-Tools' own first solution, half from the route-first cut
        (:mod:`usvmission.tour.route_first`), tabu search in each; the better split is kept.
    """

    time_limit_s: float = 2.0

    def __post_init__(self) -> None:
        if not self.time_limit_s >= 0:
            raise ValueError(f"time_limit_s must be >= 0, got {self.time_limit_s!r}")


def split_jobs(distance_m: FloatArray, starts: Sequence[int], speeds_mps: Sequence[float], jobs: Sequence[Job],
               params: SplitParams = SplitParams(), order: Sequence[int] | None = None) -> Split:
    """
    Share ``jobs`` among boats starting at matrix places ``starts`` with speeds ``speeds_mps``, the latest finish
    as early as possible: the first of :func:`split_candidates`.

    Parameters
    ----------
    distance_m
        Sailing distances between places (square, may be asymmetric); ``inf`` where there is no way.
    order
        One boat's order of every job (a survey's lines as laid, say): the search starts from its best cut into
        one stretch a boat (:func:`~usvmission.tour.route_first.split_sequence`); by default the nearest job
        next from the first boat's start.

    Raises
    ------
    TourError
        No boat can reach a job (its name is given), or the solver found no solution.
    """
    return split_candidates(distance_m, starts, speeds_mps, jobs, params, order)[0]


def split_candidates(distance_m: FloatArray, starts: Sequence[int], speeds_mps: Sequence[float], jobs: Sequence[Job],
                     params: SplitParams = SplitParams(), order: Sequence[int] | None = None) -> tuple[Split, ...]:
    """
    Every split the search found, the earliest makespan first: tabu search from OR-Tools' own first solution,
    tabu search from the route-first cut, and the cut itself (each boat one stretch of ``order``, so boats work
    apart: the one to keep where boats on interleaved lines would have to wait for each other). Parameters and
    errors as :func:`split_jobs`.
    """
    t0 = time.perf_counter()
    d = np.asarray(distance_m, dtype=np.float64)
    boats = len(starts)
    if boats == 0 or len(speeds_mps) != boats or min(speeds_mps, default=1.0) <= 0:
        raise ValueError("give each boat a start and a speed > 0")
    for job in jobs:
        if not any(np.isfinite(d[s, e]) for s in starts for e in job.ends):
            raise TourError(f"no boat can reach {job.name!r}: it lies in water none of the boats' starts connects to")
    net = _Nodes.of(d, [int(s) for s in starts], jobs)
    sequence = list(order) if order is not None else nearest_order(d, int(starts[0]), jobs)
    seed = split_sequence(d, [int(s) for s in starts], list(speeds_mps), jobs, sequence)
    share_s = params.time_limit_s / 2
    found = [_solve(net, boats, speeds_mps, None, share_s), _solve(net, boats, speeds_mps, seed, share_s),
             [tuple(v) for v in seed]]
    splits: list[Split] = []
    for visits in found:
        if visits is None or any(s.visits == tuple(visits) for s in splits):
            continue
        timed = [boat_time_s(d, int(s), v, jobs, sp) for s, v, sp in zip(starts, visits, speeds_mps)]
        if all(math.isfinite(t) for t, _ in timed):
            splits.append(Split(tuple(visits), tuple(t for t, _ in timed), tuple(m for _, m in timed), 0.0))
    if not splits:
        raise TourError(f"the fleet split found no solution for {len(jobs)} jobs and {boats} boats")
    took = time.perf_counter() - t0
    return tuple(replace(s, time_s=took) for s in sorted(splits, key=lambda s: s.makespan_s))


@dataclass(frozen=True)
class _Nodes:
    """The solver's nodes: 0..B-1 the boats' starts, B the shared open end, then one a point and two a line."""

    arc_m: FloatArray  # metres from a node's exit to the next node's entry, plus the next node's line
    hold_s: FloatArray
    job_of: tuple[tuple[int, int], ...]  # (job, entry) of each node; (-1, 0) for starts and the end
    first: tuple[int, ...]  # each job's first node
    sizes: tuple[int, ...]  # each job's nodes: 1 a point, 2 a line (its two directions)

    @staticmethod
    def of(d: FloatArray, starts: list[int], jobs: Sequence[Job]) -> _Nodes:
        place_in, place_out = [*starts, -1], [*starts, -1]
        job_of: list[tuple[int, int]] = [(-1, 0)] * (len(starts) + 1)
        first = []
        for j, job in enumerate(jobs):
            first.append(len(place_in))
            for entry in range(len(job.ends)):
                place_in.append(job.ends[entry])
                place_out.append(job.ends[1 - entry] if job.is_line else job.ends[0])
                job_of.append((j, entry))
        finite = d[np.isfinite(d)]
        big = float(finite.max(initial=0.0)) * 100.0 + 1e7  # "no way": dearer than any split that has one
        out_of, into = np.array(place_out), np.array(place_in)
        legs = d[np.ix_(np.maximum(out_of, 0), np.maximum(into, 0))]
        length = np.array([jobs[j].length_m if j >= 0 else 0.0 for j, _ in job_of])
        arc_m = np.where(np.isfinite(legs), legs, big) + length[None, :]
        arc_m[:, into < 0] = 0.0  # to the open end: free
        arc_m[out_of < 0, :] = 0.0
        np.fill_diagonal(arc_m, 0.0)
        hold = np.array([jobs[j].hold_s if j >= 0 else 0.0 for j, _ in job_of])
        return _Nodes(arc_m, hold, tuple(job_of), tuple(first), tuple(len(job.ends) for job in jobs))


def _solve(net: _Nodes, boats: int, speeds_mps: Sequence[float], seed: list[list[Visit]] | None,
           time_limit_s: float) -> list[tuple[Visit, ...]] | None:
    """One OR-Tools search: from its own first solution, or from ``seed``; each boat's visits (None: none found)."""
    from ortools.constraint_solver import pywrapcp, routing_enums_pb2
    from ortools.util.optional_boolean_pb2 import BOOL_TRUE

    n = len(net.job_of)
    manager = pywrapcp.RoutingIndexManager(n, boats, list(range(boats)), [boats] * boats)
    routing = pywrapcp.RoutingModel(manager)
    routing.SetArcCostEvaluatorOfAllVehicles(
        routing.RegisterTransitMatrix(np.rint(net.arc_m * SCALE).astype(np.int64).tolist()))
    time_units = [np.rint((net.arc_m / speed + net.hold_s[None, :]) * SCALE).astype(np.int64) for speed in speeds_mps]
    callbacks = [routing.RegisterTransitMatrix(t.tolist()) for t in time_units]
    horizon = int(min(2**62, max(int(t.sum()) for t in time_units) + 1))
    routing.AddDimensionWithVehicleTransits(callbacks, 0, horizon, True, "time")
    routing.GetDimensionOrDie("time").SetGlobalSpanCostCoefficient(SPAN_WEIGHT)
    for node, count in zip(net.first, net.sizes):
        routing.AddDisjunction([manager.NodeToIndex(node + k) for k in range(count)])  # no penalty: one is a must
    search = pywrapcp.DefaultRoutingSearchParameters()
    search.first_solution_strategy = routing_enums_pb2.FirstSolutionStrategy.PATH_CHEAPEST_ARC
    for name in LNS_OPERATORS:
        setattr(search.local_search_operators, name, BOOL_TRUE)
    if time_limit_s > 0:
        search.local_search_metaheuristic = routing_enums_pb2.LocalSearchMetaheuristic.TABU_SEARCH
    search.time_limit.FromMilliseconds(max(100, int(time_limit_s * 1000)))  # bounds the first descent too
    if seed is None:
        solution = routing.SolveWithParameters(search)
    else:
        routing.CloseModelWithParameters(search)
        routes = [[manager.NodeToIndex(net.first[v.job] + v.entry) for v in share] for share in seed]
        initial = routing.ReadAssignmentFromRoutes(routes, True)
        solution = routing.SolveFromAssignmentWithParameters(initial, search) if initial is not None else None
    if solution is None:
        return None
    visits: list[tuple[Visit, ...]] = []
    for b in range(boats):
        order: list[Visit] = []
        index = solution.Value(routing.NextVar(routing.Start(b)))
        while not routing.IsEnd(index):
            j, entry = net.job_of[manager.IndexToNode(index)]
            order.append(Visit(j, entry))
            index = solution.Value(routing.NextVar(index))
        visits.append(tuple(order))
    return visits
