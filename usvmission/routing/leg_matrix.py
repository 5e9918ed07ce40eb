"""
Sailing distances between many points of one model (survey line ends, task points, boats' starts): the straight
leg where it keeps the vessel's clearance all along (tested for every pair at once), else the length of the grid's
shortest path, ``inf`` where there is none.

What a fleet split needs as its matrix: the full network of :func:`~usvmission.routing.network.build_network`
plans and smooths a route for every pair, which for the 400 ends of 200 lines is far more than the split uses.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.grid.model import Model
from usvmission.routing.anchor import anchor_point
from usvmission.routing.exact import TOLERANCE_M, ExactWater, corridor_lengths
from usvmission.routing.search import one_to_many

FloatArray = npt.NDArray[np.float64]


def straight_ok(water: ExactWater, xy: FloatArray) -> npt.NDArray[np.bool_]:
    """(n, n) whether the straight leg between two points keeps the clearance and the buoy clearance all along
    (:meth:`~usvmission.routing.exact.ExactWater.leg_ok` for every pair at once)."""
    n = len(xy)
    i, j = np.triu_indices(n, 1)
    legs = shapely.linestrings(np.stack([xy[i], xy[j]], axis=1))
    shapely.prepare(water.free)
    ok = shapely.covers(water.free, legs)
    for geom, reach in ((water.edges, water.clearance_m), (water.marks, water.buoy_clearance_m)):
        r = reach - TOLERANCE_M
        if r <= 0 or shapely.is_empty(geom) or not ok.any():
            continue
        idx = np.flatnonzero(ok)
        ok[idx[shapely.dwithin(geom, legs[idx], r)]] = False
    out = np.zeros((n, n), dtype=bool)
    out[i, j] = ok
    out |= out.T
    np.fill_diagonal(out, True)
    return out


def leg_distances_m(model: Model, xy: FloatArray, progress: Callable[[int, int], None] | None = None,
                    straight: npt.NDArray[np.bool_] | None = None) -> FloatArray:
    """
    (n, n) metres between the points ``xy`` (the model's plane): straight where that keeps the clearance, else the
    length of the grid's shortest path between the points' cells (one Dijkstra a point, on all cores), from each
    point to its cell's centre and back out; the exact way through the water where the cells do not connect but the
    water does (a channel narrower than the cells); ``inf`` between points in water that does not connect.

    The grid's way is what the split needs to rank the pairs (a hex path is a few per cent longer than the shortest
    way through the water; the legs a boat sails are routed exactly afterwards). One exact corridor a pair was
    tried first: 45,000 pairs among the line ends of a harbour survey took minutes. ``straight`` is
    :func:`straight_ok` of the points where the caller has it already.
    """
    water = model.exact
    if water is None:
        raise ValueError("the model has no metric plane (exact water): straight legs cannot be judged")
    pts = np.asarray(xy, dtype=np.float64)
    n = len(pts)
    d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    need = ~(straight if straight is not None else straight_ok(water, pts))
    if not need.any():
        return np.asarray(d, dtype=np.float64)
    lon, lat = model.frame.to_lonlat(pts[:, 0], pts[:, 1])
    anchors = [anchor_point(model, f"point {k}", float(lat[k]), float(lon[k])) for k in range(n)]
    cells = [a.cell for a in anchors]
    grid = model.env.grid
    sources = [i for i in range(n) if need[i, i + 1:].any()]

    def run(i: int) -> list[tuple[int, float]]:
        targets = [j for j in range(i + 1, n) if need[i, j]]
        start = cells[i]
        if start is None:
            return [(j, np.inf) for j in targets]
        ok = [j for j in targets if cells[j] is not None]
        found = one_to_many(model.env, start, [c for j in ok if (c := cells[j]) is not None])
        out = [(j, np.inf) for j in targets if cells[j] is None]
        for j, path in zip(ok, found):
            if path is None:
                out.append((j, np.inf))
                continue
            cx, cy = grid.centre(path.rows, path.cols)
            way = np.column_stack([cx, cy])
            out.append((j, float(np.hypot(*np.diff(way, axis=0).T).sum() + np.hypot(*(pts[i] - way[0]))
                                 + np.hypot(*(pts[j] - way[-1])))))
        return out

    with ThreadPoolExecutor(os.cpu_count() or 1) as pool:
        for k, row in enumerate(pool.map(run, sources)):
            i = sources[k]
            for j, metres in row:
                d[i, j] = d[j, i] = metres
            if progress is not None:
                progress(k + 1, len(sources))
    # where the cells do not connect but the water does (a channel narrower than the cells): the exact way
    gone = np.triu(np.isinf(d), 1)
    for src in np.flatnonzero(gone.any(axis=1)).tolist():
        js = np.flatnonzero(gone[src])
        d[src, js] = d[js, src] = corridor_lengths(water, pts[src], pts[js])
    return np.asarray(d, dtype=np.float64)
