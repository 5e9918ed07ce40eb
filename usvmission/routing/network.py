"""
The sailing-cost network between mission points (paper section 3.2.1, Table 3).

For every pair of points: the planned, smoothed path, its length in nautical
miles and its sailing cost. Two ways to get all pairs, chosen by count:

* pairwise A* (improved) for few points;
* one multi-target Dijkstra from each point once there are more than
  ``crossover`` points (``k^2/2`` A* runs cost more than ``k`` Dijkstra runs).

The searches run on all cores (the kernels release the GIL). The sailing cost
``G(u,v) = D w(v)`` of the reverse direction differs from the forward one only
by ``w(start) - w(goal)``, so each pair is searched once and the reverse path
is the same cells backwards - unless a traffic lane could make the two ways
differ (:func:`~usvmission.routing.search.lanes_matter`): then that pair is
searched both ways.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import numpy.typing as npt

from usvmission.errors import NoPathError
from usvmission.grid.model import Model
from usvmission.routing.anchor import anchor_point
from usvmission.routing.route import (
    Route,
    corridor_route,
    reversed_route,
    route_from_path,
)
from usvmission.routing.search import GridPath, astar, lanes_matter, one_to_many

FloatArray = npt.NDArray[np.float64]
DEFAULT_CROSSOVER = 100


@dataclass(frozen=True)
class Point:
    """A named mission point."""

    name: str
    lat_deg: float
    lon_deg: float
    dwell_s: float = 0.0


@dataclass(frozen=True)
class CostNetwork:
    """Routes and costs between every pair of points (directed: ``routes[(i, j)]``)."""

    points: tuple[Point, ...]
    distance_nmi: FloatArray
    sailing_cost: FloatArray
    routes: dict[tuple[int, int], Route]
    strategy: str
    timings_s: dict[str, float] = field(default_factory=dict)

    @property
    def names(self) -> list[str]:
        """Point names in matrix order."""
        return [p.name for p in self.points]


def _reverse(path: GridPath, w_start: float, w_goal: float) -> GridPath:
    return GridPath(path.rows[::-1].copy(), path.cols[::-1].copy(), path.cost - w_goal + w_start,
                    path.traversed, path.extended, path.time_s)


def build_network(
    model: Model,
    points: Sequence[Point],
    strategy: Literal["auto", "pairwise", "one_to_all"] = "auto",
    crossover: int = DEFAULT_CROSSOVER,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> CostNetwork:
    """
    Plan every pair of points.

    Raises
    ------
    BlockedPointError, OutsideChartError
        A point is not navigable.
    NoPathError
        A point cannot be reached from the others (a closed basin); names it.
    """
    t0 = time.perf_counter()
    anchors = [anchor_point(model, p.name, p.lat_deg, p.lon_deg) for p in points]
    cells = [a.cell if a.cell is not None else (-1, -1) for a in anchors]
    n = len(points)
    chosen = strategy if strategy != "auto" else ("pairwise" if n <= crossover else "one_to_all")
    directed = model.env.directional
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    workers = workers or os.cpu_count() or 1
    found: dict[tuple[int, int], GridPath | None] = {}
    if chosen == "pairwise":
        def run(pair: tuple[int, int]) -> tuple[tuple[int, int], GridPath | None]:
            i, j = pair
            if anchors[i].cell is None or anchors[j].cell is None:
                return pair, None
            try:
                return pair, astar(model.env, cells[i], cells[j], "guided", (points[i].name, points[j].name))
            except NoPathError:
                return pair, None
        with ThreadPoolExecutor(workers) as pool:
            for k, (pair, path) in enumerate(pool.map(run, pairs)):
                found[pair] = path
                if progress:
                    progress(k + 1, len(pairs))
        if directed:  # search the way back only where a lane could make it differ
            back = [(j, i) for (i, j), path in found.items() if path is None or lanes_matter(model.env, path)]
            with ThreadPoolExecutor(workers) as pool:
                found.update(pool.map(run, back))
    else:
        def run_src(i: int) -> list[tuple[tuple[int, int], GridPath | None]]:
            targets = [j for j in range(n) if (j != i if directed else j > i)]
            if anchors[i].cell is None:
                return [((i, j), None) for j in targets]
            ok = [j for j in targets if anchors[j].cell is not None]
            got = dict(zip(ok, one_to_many(model.env, cells[i], [cells[j] for j in ok])))
            return [((i, j), got.get(j)) for j in targets]
        sources = range(n) if directed else range(n - 1)
        with ThreadPoolExecutor(workers) as pool:
            for k, results in enumerate(pool.map(run_src, sources)):
                found.update(results)
                if progress:
                    progress(k + 1, len(sources))
    corridors: dict[tuple[int, int], Route] = {}
    blocked = [pair for pair, path in found.items() if path is None]
    if blocked and model.exact is not None:  # where the cells block, the exact corridor may still join them
        for i, j in blocked:
            try:
                corridors[(i, j)] = corridor_route(model, anchors[i], anchors[j])
            except NoPathError:
                continue
    t1 = time.perf_counter()
    reach = np.eye(n, dtype=bool)
    for (i, j), path in found.items():
        reach[i, j] = path is not None or (i, j) in corridors
        if (j, i) not in found:
            reach[j, i] = reach[i, j]
    for i in range(n):
        if n > 1 and (reach[i].sum() == 1 or reach[:, i].sum() == 1):
            other = 0 if i else 1
            if model.exact is not None:  # say why: the enclosing water, and any passage too narrow
                corridor_route(model, anchors[other], anchors[i])
            raise NoPathError(points[other].name, points[i].name,
                              f"{points[i].name} cannot be reached from any other point: it is enclosed at this clearance")
    dist = np.full((n, n), np.inf)
    cost = np.full((n, n), np.inf)
    np.fill_diagonal(dist, 0.0)
    np.fill_diagonal(cost, 0.0)
    routes: dict[tuple[int, int], Route] = {}
    w = [model.env.weight_at(*c) for c in cells]
    _ = model.env.clear_blocks  # build the shared lookup layers once, before the threads

    def smooth(item: tuple[tuple[int, int], GridPath]) -> list[tuple[int, int, Route]]:
        (i, j), path = item
        fwd = route_from_path(model, path, anchors[i], anchors[j], "guided")
        legs = [(i, j, fwd)]
        if (j, i) not in found:  # the same cells backwards are the best way back
            legs.append((j, i, reversed_route(model, fwd, _reverse(path, w[i], w[j]))))
        return legs

    todo = [(pair, path) for pair, path in found.items() if path is not None]
    with ThreadPoolExecutor(workers) as pool:  # the smoothing kernels release the GIL too
        smoothed = [leg for legs in pool.map(smooth, todo) for leg in legs]
    for (i, j), r in corridors.items():
        smoothed.append((i, j, r))
        if (j, i) not in found:
            smoothed.append((j, i, reversed_route(model, r, r.search)))
    for a, b, r in smoothed:
        routes[(a, b)] = r
        dist[a, b] = r.metrics.distance_nmi
        cost[a, b] = r.search.cost
    t2 = time.perf_counter()
    return CostNetwork(tuple(points), dist, cost, routes, chosen, {"search": t1 - t0, "smooth": t2 - t1})
