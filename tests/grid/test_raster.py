"""Raster kernels of the grid (usvmission.grid.raster)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_hex_ring_nearest_is_the_least_hex_distance_to_a_cell_below_the_level(seed: int) -> None:
    from usvmission.grid.hexgrid import offset_distance
    from usvmission.grid.raster import hex_ring_nearest

    rng = np.random.default_rng(seed)
    nr, nc = (int(v) for v in rng.integers(1, 50, 2))
    nav = rng.random((nr, nc)) < rng.random()
    level = (rng.random((nr, nc)) < rng.random()).astype(np.uint8) * 2
    r, c, cap, below = int(rng.integers(0, nr)), int(rng.integers(0, nc)), int(rng.integers(0, 90)), int(rng.integers(1, 3))
    rows, cols = np.nonzero(nav & (level < below))
    want = min([cap, *(int(offset_distance(r, c, a, b)) for a, b in zip(rows, cols))])
    assert hex_ring_nearest(nav, level, below, r, c, cap) == want
