"""Route metrics: potential hazards counted over the path's cells equal the whole-grid count."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.maps import random_env
from usvmission.grid.hexgrid import EVEN_ROW_NEIGHBOURS, ODD_ROW_NEIGHBOURS
from usvmission.grid.raster import segment_cells
from usvmission.routing.route import potential_hazards


def whole_grid_count(env, xy) -> int:  # type: ignore[no-untyped-def]
    """The reference: mark touched cells and neighbours on a padded copy of the grid, count unnavigable ones."""
    nrows, ncols = env.grid.shape
    near = np.zeros((nrows + 2, ncols + 2), dtype=bool)
    for p, q in zip(xy[:-1], xy[1:]):
        rows, cols = segment_cells(env.grid, p[0], p[1], q[0], q[1])
        keep = (rows >= -1) & (rows <= nrows) & (cols >= -1) & (cols <= ncols)
        rows, cols = rows[keep], cols[keep]
        near[rows + 1, cols + 1] = True
        for parity in (0, 1):
            sel = (rows & 1) == parity
            for dr, dc in ODD_ROW_NEIGHBOURS if parity else EVEN_ROW_NEIGHBOURS:
                near[np.clip(rows[sel] + dr + 1, 0, nrows + 1), np.clip(cols[sel] + dc + 1, 0, ncols + 1)] = True
    blocked = np.ones((nrows + 2, ncols + 2), dtype=bool)
    blocked[1:-1, 1:-1] = ~env.navigable
    return int((near & blocked).sum())


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.lists(st.tuples(st.floats(-0.05, 1.05), st.floats(-0.05, 1.05)), min_size=2, max_size=6))
def test_potential_hazards_match_the_whole_grid_count(seed: int, pts: list[tuple[float, float]]) -> None:
    _, env = random_env(seed)
    x0, y0, x1, y1 = env.grid.bounds()
    xy = np.array([(x0 + u * (x1 - x0), y0 + v * (y1 - y0)) for u, v in pts])
    assert potential_hazards(env, xy) == whole_grid_count(env, xy)
