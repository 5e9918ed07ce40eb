"""
Local search on open paths with a fixed start and goal: 2-opt and Or-opt.

Positions 0 (start) and n-1 (goal) never move. 2-opt reverses a stretch and is
used only on symmetric matrices; Or-opt moves a run of 1-3 points elsewhere
without reversing it, so it is right for asymmetric costs too. Both use first
improvement until no move gains.
"""

from __future__ import annotations

import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@numba.njit(cache=True)
def _is_symmetric(d: FloatArray) -> bool:
    n = d.shape[0]
    for i in range(n):
        for j in range(i + 1, n):
            a, b = d[i, j], d[j, i]
            if a != b and abs(a - b) > 1e-9 * max(abs(a), abs(b)):
                return False
    return True


@numba.njit(cache=True)
def two_opt(d: FloatArray, p: IntArray) -> bool:
    """One sweep of 2-opt moves in place; True if any improved."""
    n = p.size
    improved = False
    for i in range(0, n - 3):
        a, b = p[i], p[i + 1]
        dab = d[a, b]
        for j in range(i + 2, n - 1):
            c, e = p[j], p[j + 1]
            gain = dab + d[c, e] - d[a, c] - d[b, e]
            if gain > 1e-10 * (dab + d[c, e]):
                lo, hi = i + 1, j
                while lo < hi:
                    p[lo], p[hi] = p[hi], p[lo]
                    lo += 1
                    hi -= 1
                improved = True
                a, b = p[i], p[i + 1]
                dab = d[a, b]
    return improved


@numba.njit(cache=True)
def or_opt(d: FloatArray, p: IntArray) -> bool:
    """One sweep of Or-opt moves (runs of 1-3 points) in place; True if any improved."""
    n = p.size
    improved = False
    for seg in range(1, 4):
        i = 1
        while i + seg - 1 <= n - 2:
            j = i + seg - 1  # run p[i..j]
            prev, nxt = p[i - 1], p[j + 1]
            first, last = p[i], p[j]
            remove_gain = d[prev, first] + d[last, nxt] - d[prev, nxt]
            best_gain = 1e-10 * (d[prev, first] + d[last, nxt])
            best_k = -1
            for k in range(0, n - 1):  # insert between p[k] and p[k+1]
                if k >= i - 1 and k <= j:
                    continue
                x, y = p[k], p[k + 1]
                gain = remove_gain - (d[x, first] + d[last, y] - d[x, y])
                if gain > best_gain:
                    best_gain = gain
                    best_k = k
            if best_k >= 0:
                run = p[i : j + 1].copy()
                if best_k < i:
                    for q in range(i - 1, best_k, -1):
                        p[q + seg] = p[q]
                    p[best_k + 1 : best_k + 1 + seg] = run
                else:
                    for q in range(j + 1, best_k + 1):
                        p[q - seg] = p[q]
                    p[best_k - seg + 1 : best_k + 1] = run
                improved = True
            else:
                i += 1
    return improved


@numba.njit(cache=True)
def local_search_kernel(d: FloatArray, path: IntArray) -> IntArray:
    """2-opt (symmetric costs only) and Or-opt until neither gains."""
    p = path.copy()
    if p.size < 4:
        return p
    sym = _is_symmetric(d)
    for _ in range(10_000):
        changed = False
        if sym and two_opt(d, p):
            changed = True
        if or_opt(d, p):
            changed = True
        if not changed:
            break
    return p


@numba.njit(cache=True)
def _double_bridge(p: IntArray) -> IntArray:
    n = p.size
    inner = n - 2
    cuts = np.sort(np.random.choice(inner - 1, 3, replace=False) + 1) + 1
    a, b, c = cuts[0], cuts[1], cuts[2]
    out = np.empty(n, dtype=np.int64)
    k = 0
    for seg in ((0, a), (b, c), (a, b), (c, n)):
        for q in range(seg[0], seg[1]):
            out[k] = p[q]
            k += 1
    return out


@numba.njit(cache=True)
def perturbed_search_kernel(d: FloatArray, path: IntArray, kicks: int, seed: int) -> IntArray:
    """Iterated local search: double-bridge kicks on the interior, kept when they improve."""
    np.random.seed(seed)
    best = local_search_kernel(d, path)
    if best.size < 8:
        return best
    best_len = 0.0
    for i in range(best.size - 1):
        best_len += d[best[i], best[i + 1]]
    for _ in range(kicks):
        cand = local_search_kernel(d, _double_bridge(best))
        length = 0.0
        for i in range(cand.size - 1):
            length += d[cand[i], cand[i + 1]]
        if length < best_len - 1e-12 * best_len:
            best, best_len = cand, length
    return best
