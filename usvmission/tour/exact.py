"""
Exact open-path ordering by Held-Karp dynamic programming.

``dp[S][j]`` is the cheapest path from the start through the task set ``S``
ending at task ``j``; the answer adds the arc from the last task to the goal.
Time ``O(2^k k^2)``, memory ``O(2^k k)`` for ``k`` task points: about 0.1 s and
40 MB at k = 18.
"""

from __future__ import annotations

import numba
import numpy as np
import numpy.typing as npt

from usvmission.errors import TourError
from usvmission.tour.limits import MAX_EXACT_TASKS

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@numba.njit(cache=True)
def held_karp_kernel(d: FloatArray, s: int, t: int) -> tuple[IntArray, float]:
    """Optimal path s -> all other points -> t on cost matrix ``d`` (inf = no arc)."""
    n = d.shape[0]
    tasks = np.empty(n - 2, dtype=np.int64)
    k = 0
    for i in range(n):
        if i != s and i != t:
            tasks[k] = i
            k += 1
    if k == 0:
        out = np.array([s, t], dtype=np.int64)
        return out, d[s, t]
    full = 1 << k
    dp = np.full((full, k), np.inf)
    par = np.full((full, k), -1, dtype=np.int8)
    for j in range(k):
        dp[1 << j, j] = d[s, tasks[j]]
    for mask in range(1, full):
        for j in range(k):
            if not (mask >> j) & 1:
                continue
            cur = dp[mask, j]
            if cur == np.inf:
                continue
            for nxt in range(k):
                if (mask >> nxt) & 1:
                    continue
                nm = mask | (1 << nxt)
                val = cur + d[tasks[j], tasks[nxt]]
                if val < dp[nm, nxt]:
                    dp[nm, nxt] = val
                    par[nm, nxt] = j
    best = np.inf
    last = -1
    for j in range(k):
        val = dp[full - 1, j] + d[tasks[j], t]
        if val < best:
            best = val
            last = j
    out = np.empty(n, dtype=np.int64)
    out[0] = s
    out[n - 1] = t
    if last < 0:
        return out[:0], np.inf
    mask = full - 1
    pos = n - 2
    j = last
    while j >= 0:
        out[pos] = tasks[j]
        pos -= 1
        pj = par[mask, j]
        mask ^= 1 << j
        j = pj
    return out, best


def held_karp(d: FloatArray, s: int, t: int) -> tuple[IntArray, float]:
    """Exact ordering; raises TourError past MAX_EXACT_TASKS task points."""
    k = d.shape[0] - 2
    if k > MAX_EXACT_TASKS:
        raise TourError(f"exact solver is limited to {MAX_EXACT_TASKS} task points, got {k}")
    return held_karp_kernel(np.ascontiguousarray(d, dtype=np.float64), int(s), int(t))
