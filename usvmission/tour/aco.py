"""
The paper's improved ant colony optimisation (section 3.2.3, eq. 20-25).

* transition, eq. (20): ``p_ij ~ tau_ij**alpha * eta_ij**beta`` over unvisited
  points, ``eta_ij = 1 / d_ij``;
* pheromone intensity, eq. (21): ``Q(t) = Q1`` for ``t <= T1``, ``Q2`` for
  ``T1 < t <= T2``, ``Q3`` for ``T2 < t <= T3``; the colony runs ``T3`` cycles;
* deposit, eq. (22): ``Q(t) / L_k`` on every arc of ant k's tour;
* evaporation, eq. (23)-(24): ``tau <- (1 - rho(t)) tau + sum_k dtau_k``;
* eq. (25): ``rho(t0) = 0.5``; when the best tour has not improved for ``N``
  cycles, ``rho <- max(0.98 rho, rho_min)``;
* the virtual border (Figure 11): an arc between the start and the target point
  cheaper than every other arc (``virtual_factor`` times the cheapest), so an
  open start -> goal path is a closed loop; a loop is cut at that arc at the end
  (a loop that does not use it gives no valid path and cannot be the best).

The paper gives no values for alpha, beta, m, Q1-3, T1-3, N or rho_min; the
defaults below are ours (documented in :class:`AcoParams`). ``Q`` values are
multiples of the nearest-neighbour tour length, so the colony behaves the same
whatever the unit of the costs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from usvmission.tour.local import local_search_kernel

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class AcoParams:
    """
    Parameters of the improved ACO.

    Parameters
    ----------
    ants
        Number of ants m (0: one per point).
    alpha, beta
        Weights of pheromone and of heuristic ``1/d`` in eq. (20).
    thresholds
        ``(T1, T2, T3)`` of eq. (21); the colony runs T3 cycles.
    q_values
        ``(Q1, Q2, Q3)`` of eq. (21), in multiples of the nearest-neighbour tour length.
    rho0, rho_decay, rho_min, stall_cycles
        Eq. (25): initial evaporation 0.5, factor 0.98, floor, and N.
    virtual_factor
        Cost of the virtual border as a fraction of the cheapest real arc.
    polish
        Apply 2-opt/Or-opt to each cycle's best tour (beyond the paper; off for ``solver="aco"``).
    """

    ants: int = 0
    alpha: float = 1.0
    beta: float = 5.0
    thresholds: tuple[int, int, int] = (60, 140, 200)
    q_values: tuple[float, float, float] = (1.0, 2.0, 4.0)
    rho0: float = 0.5
    rho_decay: float = 0.98
    rho_min: float = 0.1
    stall_cycles: int = 10
    virtual_factor: float = 0.01
    polish: bool = False

    def __post_init__(self) -> None:
        t1, t2, t3 = self.thresholds
        if not 0 < t1 < t2 < t3:
            raise ValueError(f"thresholds must satisfy 0 < T1 < T2 < T3, got {self.thresholds}")
        if not (0 < self.rho_min <= self.rho0 <= 1):
            raise ValueError(f"need 0 < rho_min <= rho0 <= 1, got {self.rho_min}, {self.rho0}")
        if self.alpha < 0 or self.beta < 0 or self.ants < 0:
            raise ValueError("alpha, beta and ants must be >= 0")
        if not 0 < self.virtual_factor < 1:
            raise ValueError("virtual_factor must be in (0, 1)")


@numba.njit(cache=True)
def _nn_length(d: FloatArray, s: int, t: int) -> float:
    n = d.shape[0]
    seen = np.zeros(n, dtype=np.bool_)
    seen[s] = True
    seen[t] = True
    cur = s
    total = 0.0
    for _ in range(n - 2):
        best = -1
        bd = np.inf
        for j in range(n):
            if not seen[j] and d[cur, j] < bd:
                bd = d[cur, j]
                best = j
        if best < 0:
            return np.inf
        total += bd
        seen[best] = True
        cur = best
    return float(total + d[cur, t])


@numba.njit(cache=True)
def _open_path(cycle: IntArray, s: int, t: int) -> IntArray:
    """Cut a cycle at the virtual s-t arc into a path s -> ... -> t (empty if the arc is unused)."""
    n = cycle.size
    out = np.empty(n, dtype=np.int64)
    for i in range(n):
        a = cycle[i]
        b = cycle[(i + 1) % n]
        if a == t and b == s:  # walked t -> s: the path is s ... t forward
            for k in range(n):
                out[k] = cycle[(i + 1 + k) % n]
            return out
        if a == s and b == t:  # walked s -> t: the path is s ... t backward
            for k in range(n):
                out[k] = cycle[(i - k) % n]
            return out
    return np.empty(0, dtype=np.int64)


@numba.njit(cache=True)
def _path_len(d: FloatArray, p: IntArray) -> float:
    total = 0.0
    for i in range(p.size - 1):
        total += d[p[i], p[i + 1]]
    return total


@numba.njit(cache=True)
def aco_kernel(
    d: FloatArray, s: int, t: int, ants: int, alpha: float, beta: float,
    thresholds: IntArray, q_values: FloatArray, rho0: float, rho_decay: float, rho_min: float,
    stall_cycles: int, virtual_factor: float, polish: bool, seed: int,
) -> tuple[IntArray, float, FloatArray, FloatArray, FloatArray]:
    """Run the colony; returns the best open path, its length, best length and rho per cycle, and the colony."""
    np.random.seed(seed)
    n = d.shape[0]
    cheapest = np.inf
    for i in range(n):
        for j in range(n):
            if i != j and d[i, j] > 0 and d[i, j] < cheapest:
                cheapest = d[i, j]
    if not np.isfinite(cheapest):
        cheapest = 1.0
    virtual = virtual_factor * cheapest
    dd = d.copy()
    dd[s, t] = virtual
    dd[t, s] = virtual
    eta = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            if i != j and np.isfinite(dd[i, j]):
                eta[i, j] = (1.0 / max(dd[i, j], 1e-12 * cheapest)) ** beta
    l_nn = _nn_length(d, s, t)
    scale = l_nn if np.isfinite(l_nn) and l_nn > 0 else 1.0
    tau = np.ones((n, n))
    rho = rho0
    best_path = np.empty(0, dtype=np.int64)
    best_len = np.inf
    n_iter = thresholds[2]
    history = np.full(n_iter, np.inf)
    rhos = np.empty(n_iter)
    colony = np.full((n_iter, 2), np.nan)  # per iteration: its best ant's and its mean ant's open-path length
    stall = 0
    m = ants if ants > 0 else n
    cycle = np.empty(n, dtype=np.int64)
    visited = np.zeros(n, dtype=np.bool_)
    prob = np.empty(n)
    cycles = np.empty((m, n), dtype=np.int64)
    lengths = np.empty(m)
    for it in range(n_iter):
        tcycle = it + 1
        q = q_values[0] if tcycle <= thresholds[0] else (q_values[1] if tcycle <= thresholds[1] else q_values[2])
        q *= scale
        it_best = -1
        it_best_len = np.inf
        it_sum = 0.0
        it_count = 0
        for k in range(m):
            visited[:] = False
            cur = np.random.randint(n)
            cycle[0] = cur
            visited[cur] = True
            ok = True
            for step in range(1, n):
                total = 0.0
                for j in range(n):
                    if visited[j]:
                        prob[j] = 0.0
                    else:
                        prob[j] = (tau[cur, j] ** alpha) * eta[cur, j]
                        total += prob[j]
                if total <= 0.0:
                    ok = False
                    break
                r = np.random.random() * total
                acc = 0.0
                nxt = -1
                for j in range(n):
                    if prob[j] > 0.0:
                        acc += prob[j]
                        nxt = j
                        if acc >= r:
                            break
                cycle[step] = nxt
                visited[nxt] = True
                cur = nxt
            length = np.inf
            if ok and np.isfinite(dd[cycle[n - 1], cycle[0]]):
                length = 0.0
                for i in range(n):
                    length += dd[cycle[i], cycle[(i + 1) % n]]
            cycles[k, :] = cycle
            lengths[k] = length
            if length < np.inf:
                path = _open_path(cycle, s, t)
                if path.size == n:
                    plen = _path_len(d, path)
                    it_sum += plen
                    it_count += 1
                    if plen < it_best_len:
                        it_best_len = plen
                        it_best = k
        # evaporation and deposit, eq. (22)-(24)
        for i in range(n):
            for j in range(n):
                tau[i, j] *= 1.0 - rho
        for k in range(m):
            if lengths[k] < np.inf:
                dep = q / lengths[k]
                for i in range(n):
                    a = cycles[k, i]
                    b = cycles[k, (i + 1) % n]
                    tau[a, b] += dep
                    tau[b, a] += dep
        improved = False
        if it_best >= 0:
            path = _open_path(cycles[it_best], s, t)
            plen = it_best_len
            if polish:
                path = local_search_kernel(d, path)
                plen = _path_len(d, path)
                dep = q / max(plen, 1e-300)
                for i in range(n - 1):
                    tau[path[i], path[i + 1]] += dep
                    tau[path[i + 1], path[i]] += dep
            if plen < best_len - 1e-12 * max(1.0, abs(best_len) if np.isfinite(best_len) else 1.0):
                best_len = plen
                best_path = path.copy()
                improved = True
        stall = 0 if improved else stall + 1
        if stall >= stall_cycles:  # eq. (25)
            rho = max(rho * rho_decay, rho_min)
        history[it] = best_len
        rhos[it] = rho
        if it_count:
            colony[it, 0] = it_best_len
            colony[it, 1] = it_sum / it_count
    return best_path, best_len, history, rhos, colony


def run_aco(d: FloatArray, s: int, t: int, params: AcoParams,
            seed: int) -> tuple[IntArray, float, FloatArray, FloatArray, FloatArray]:
    """
    Run the improved ACO on cost matrix ``d`` (inf = no arc) from ``s`` to ``t``.

    Returns the path, its length, the best length so far per iteration, rho per iteration (eq. 25) and, per
    iteration, the length of that iteration's best ant and the mean over its ants (NaN where none finished).
    """
    return aco_kernel(
        np.ascontiguousarray(d, dtype=np.float64), int(s), int(t), int(params.ants), float(params.alpha),
        float(params.beta), np.asarray(params.thresholds, dtype=np.int64), np.asarray(params.q_values, dtype=np.float64),
        float(params.rho0), float(params.rho_decay), float(params.rho_min), int(params.stall_cycles),
        float(params.virtual_factor), bool(params.polish), int(seed) % (2**32),
    )

