"""
The binary heap the grid kernels share: three parallel arrays (first key, second key, node), sifted into a hole.

The arrays are the caller's; :func:`grow` doubles them when full. Entries compare by (first key, second key).
"""

from __future__ import annotations

import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
NodeArray = npt.NDArray[np.int64]


@numba.njit(cache=True, inline="always")
def push(hf: FloatArray, hh: FloatArray, hn: NodeArray, n: int, f: float, h: float, node: int) -> int:
    """Add ``node`` with keys (f, h) to the heap of ``n`` entries (parents move down into the hole); the new size."""
    i = n
    while i > 0:
        p = (i - 1) >> 1
        if hf[p] < f or (hf[p] == f and hh[p] <= h):
            break
        hf[i] = hf[p]
        hh[i] = hh[p]
        hn[i] = hn[p]
        i = p
    hf[i] = f
    hh[i] = h
    hn[i] = node
    return n + 1


@numba.njit(cache=True, inline="always")
def pop(hf: FloatArray, hh: FloatArray, hn: NodeArray, n: int) -> int:
    """Remove the least entry (``hn[0]``, read it first); the last entry sinks from the root into the hole."""
    n -= 1
    f = hf[n]
    h = hh[n]
    node = hn[n]
    i = 0
    while True:
        a = 2 * i + 1
        if a >= n:
            break
        b = a + 1
        m = a
        if b < n and (hf[b] < hf[a] or (hf[b] == hf[a] and hh[b] < hh[a])):
            m = b
        if f < hf[m] or (f == hf[m] and h <= hh[m]):
            break
        hf[i] = hf[m]
        hh[i] = hh[m]
        hn[i] = hn[m]
        i = m
    hf[i] = f
    hh[i] = h
    hn[i] = node
    return n


@numba.njit(cache=True, inline="always")
def grow(hf: FloatArray, hh: FloatArray, hn: NodeArray, n: int) -> tuple[FloatArray, FloatArray, NodeArray]:
    """The heap's arrays, doubled when its ``n`` entries fill them (else the same arrays)."""
    if n < hf.size:
        return hf, hh, hn
    hf2 = np.empty(2 * n, dtype=np.float64)
    hh2 = np.empty(2 * n, dtype=np.float64)
    hn2 = np.empty(2 * n, dtype=np.int64)
    hf2[:n] = hf[:n]
    hh2[:n] = hh[:n]
    hn2[:n] = hn[:n]
    return hf2, hh2, hn2
