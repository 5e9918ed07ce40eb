"""
Path smoothing (paper section 3.1.3) and the checks it rests on.

A straight segment may replace a stretch of the path when

1. every grid cell the segment touches is navigable - navigable cells lie
   wholly inside the navigable area (land, shallows and hazard clearances
   excluded), so the segment then never clips a corner of land or a hazard;
2. its safety is not lower than that of the stretch it replaces: the highest
   eq. (2) weight among the cells it touches is at most the highest weight on
   the stretch.

:func:`smooth_paper` is the paper's procedure: from node i, drop i+1, i+2, ...
while the segment from i stays clear, then continue from the last node that
could be reached. :func:`refine` goes beyond it: it shortcuts to the farthest
visible waypoint and pulls every corner toward the straight line between its
neighbours while both checks still hold.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from usvmission.grid.costs import EnvironmentModel
from usvmission.grid.raster import grid_params, segment_worst_kernel

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
#: Conservative tolerance of the segment test (relative to the cell side): near-touching counts.
TOUCH_TOL = 1e-6


@dataclass(frozen=True)
class SmoothParams:
    """
    Parameters of smoothing.

    Parameters
    ----------
    refine
        Run the refinement beyond the paper (farthest-visible shortcut and corner pulling).
    pull_rounds
        Rounds of corner pulling.
    lookahead
        How many waypoints ahead the farthest-visible shortcut looks.
    """

    refine: bool = True
    pull_rounds: int = 6
    lookahead: int = 64


class Checker:
    """Segment checks against one environment model."""

    def __init__(self, env: EnvironmentModel) -> None:
        self.env = env
        self.params = grid_params(env.grid)

    def max_weight(self, p: FloatArray, q: FloatArray, limit: float = np.inf) -> float:
        """Highest weight a segment touches (inf if it touches unnavigable cells; may stop early above ``limit``)."""
        kind, x0, y0, s, _, _ = self.params
        env = self.env
        return float(segment_worst_kernel(
            env.navigable, env.cost_class, env.cost_table, env.clear_runs, env.clear_blocks, env.lanes, env.lane_dirs,
            kind, x0, y0, s, float(p[0]), float(p[1]), float(q[0]), float(q[1]), TOUCH_TOL, limit,
        ))

    def ok(self, p: FloatArray, q: FloatArray, limit: float) -> bool:
        """Whether a segment is clear and no less safe than ``limit`` (a weight)."""
        return self.max_weight(p, q, limit + 1e-12) <= limit + 1e-12


def raw_points(env: EnvironmentModel, rows: IntArray, cols: IntArray, start_xy: FloatArray, goal_xy: FloatArray) -> FloatArray:
    """The raw polyline: the exact start, the centres of the interior cells, the exact goal."""
    cx, cy = env.grid.centre(rows, cols)
    pts = np.column_stack([cx, cy])
    pts[0] = start_xy
    pts[-1] = goal_xy
    return pts


@numba.njit(cache=True, nogil=True)
def smooth_paper_kernel(
    nav: npt.NDArray[np.bool_], ncls: npt.NDArray[np.uint8], wtable: FloatArray, runs: npt.NDArray[np.uint8],
    blocks: npt.NDArray[np.bool_], lane: npt.NDArray[np.uint8], lane_dirs: FloatArray,
    kind: int, x0: float, y0: float, s: float, pts: FloatArray, weights: FloatArray,
) -> IntArray:
    """The paper's greedy smoothing, compiled: the limit of each test is a running maximum."""
    n = pts.shape[0]
    keep = np.empty(n, dtype=np.int64)
    keep[0] = 0
    m = 1
    a = 0
    j = 2
    limit = max(weights[0], weights[1])
    while j < n:
        if weights[j] > limit:
            limit = weights[j]
        worst = segment_worst_kernel(nav, ncls, wtable, runs, blocks, lane, lane_dirs, kind, x0, y0, s,
                                     pts[a, 0], pts[a, 1], pts[j, 0], pts[j, 1], TOUCH_TOL, limit + 1e-12)
        if worst <= limit + 1e-12:
            j += 1
            continue
        a = j - 1
        keep[m] = a
        m += 1
        j = a + 2
        limit = max(weights[a], weights[a + 1]) if a + 1 < n else weights[a]
    keep[m] = n - 1
    return keep[: m + 1].copy()


def smooth_paper(checker: Checker, pts: FloatArray, weights: FloatArray) -> IntArray:
    """
    The paper's smoothing: indices into ``pts`` of the waypoints kept.

    From node a, drop a+1, a+2, ... while the segment from a to j touches only navigable cells no
    riskier than the stretch a..j it replaces (its highest eq. (2) weight); then continue from j - 1.
    ``weights[k]`` is the weight of the cell of ``pts[k]``.
    """
    n = len(pts)
    if n <= 2:
        return np.arange(n, dtype=np.int64)
    env = checker.env
    kind, x0, y0, s, _, _ = checker.params
    return smooth_paper_kernel(env.navigable, env.cost_class, env.cost_table, env.clear_runs, env.clear_blocks,
                               env.lanes, env.lane_dirs, kind, x0, y0, s, np.ascontiguousarray(pts, dtype=np.float64),
                               np.ascontiguousarray(weights, dtype=np.float64))


def _shortcut(checker: Checker, pts: FloatArray, weights: FloatArray, idx: IntArray, lookahead: int) -> IntArray:
    out = [int(idx[0])]
    k = 0
    while k < len(idx) - 1:
        best = k + 1
        for m in range(min(len(idx) - 1, k + lookahead), k + 1, -1):
            a, b = int(idx[k]), int(idx[m])
            if checker.ok(pts[a], pts[b], float(weights[a : b + 1].max())):
                best = m
                break
        out.append(int(idx[best]))
        k = best
    return np.asarray(out, dtype=np.int64)


def _pull(checker: Checker, pts: FloatArray, weights: FloatArray, idx: IntArray, xy: FloatArray, rounds: int) -> FloatArray:
    out = xy.copy()
    for _ in range(rounds):
        moved = False
        for k in range(1, len(out) - 1):
            a, b, c = out[k - 1], out[k], out[k + 1]
            ac = c - a
            den = float(ac @ ac)
            if den == 0.0:
                continue
            t = float(np.clip((b - a) @ ac / den, 0.0, 1.0))
            target = a + t * ac
            lim1 = float(weights[idx[k - 1] : idx[k] + 1].max())
            lim2 = float(weights[idx[k] : idx[k + 1] + 1].max())
            lo, hi = 0.0, 1.0
            if not (checker.ok(a, target, lim1) and checker.ok(target, c, lim2)):
                for _ in range(12):
                    mid = 0.5 * (lo + hi)
                    q = b + mid * (target - b)
                    if checker.ok(a, q, lim1) and checker.ok(q, c, lim2):
                        lo = mid
                    else:
                        hi = mid
                hi = lo
            if hi > 1e-3:
                out[k] = b + hi * (target - b)
                moved = True
        if not moved:
            break
    return out


def refine(checker: Checker, pts: FloatArray, weights: FloatArray, idx: IntArray, params: SmoothParams) -> tuple[IntArray, FloatArray]:
    """
    Beyond the paper: farthest-visible shortcuts, then corner pulling.

    Returns the kept indices and their (possibly moved) coordinates.
    """
    idx = _shortcut(checker, pts, weights, idx, params.lookahead)
    xy = _pull(checker, pts, weights, idx, pts[idx], params.pull_rounds)
    keep = [0]
    for k in range(1, len(xy) - 1):
        a, b, c = xy[keep[-1]], xy[k], xy[k + 1]
        cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
        scale = float(np.hypot(*(c - a))) ** 2
        if abs(cross) > 1e-9 * max(scale, 1e-300):
            keep.append(k)
    keep.append(len(xy) - 1)
    return idx[keep], xy[keep]
