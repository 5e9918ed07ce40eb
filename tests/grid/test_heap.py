"""The kernels' binary heap: entries leave in (first key, second key) order, through growth."""

from __future__ import annotations

import numba
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.grid import heap


@numba.njit(cache=True)
def _heap_sort(f: np.ndarray, h: np.ndarray) -> np.ndarray:  # type: ignore[type-arg]
    hf = np.empty(2, dtype=np.float64)
    hh = np.empty(2, dtype=np.float64)
    hn = np.empty(2, dtype=np.int64)
    n = 0
    for i in range(f.size):
        hf, hh, hn = heap.grow(hf, hh, hn, n)
        n = heap.push(hf, hh, hn, n, f[i], h[i], i)
    out = np.empty(f.size, dtype=np.int64)
    for i in range(f.size):
        out[i] = hn[0]
        n = heap.pop(hf, hh, hn, n)
    return out


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 3)), min_size=1, max_size=300))
def test_entries_leave_in_key_order(keys: list[tuple[int, int]]) -> None:
    f = np.array([k[0] for k in keys], dtype=np.float64)
    h = np.array([k[1] for k in keys], dtype=np.float64)
    order = _heap_sort(f, h)
    assert sorted(order.tolist()) == list(range(len(keys)))
    got = list(zip(f[order].tolist(), h[order].tolist()))
    assert got == sorted(got)
