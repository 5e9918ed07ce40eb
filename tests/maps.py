"""Random maps for property tests: islands in a box, as a hex environment model."""

from __future__ import annotations

import numpy as np
import shapely

from usvmission.charts.navigable import NavigableArea
from usvmission.geo import LocalFrame
from usvmission.grid.costs import build_environment
from usvmission.grid.hexgrid import HexGrid
from usvmission.grid.squaregrid import SquareGrid

FRAME = LocalFrame(0, 0, "lonlat")


def random_area(seed: int, n_islands: int = 8, size: float = 100.0) -> NavigableArea:
    """A square of water with random round and angular islands."""
    rng = np.random.default_rng(seed)
    sea = shapely.box(0, 0, size, size)
    blobs = [
        shapely.Point(*rng.uniform(0, size, 2)).buffer(rng.uniform(2, 14), quad_segs=int(rng.integers(1, 6)))
        for _ in range(n_islands)
    ]
    land = shapely.union_all(blobs)
    return NavigableArea(FRAME, shapely.difference(sea, land), land, shapely.Polygon(), sea)


def random_env(seed: int, side: float = 2.0, square: int = 0):  # type: ignore[no-untyped-def]
    """Environment model on a random map."""
    area = random_area(seed)
    grid = (SquareGrid if square else HexGrid).covering((0, 0, 100, 100), side, FRAME)
    return area, build_environment(area, grid, square or 8)


def random_navigable_cells(env, seed: int, k: int = 2):  # type: ignore[no-untyped-def]
    """k random navigable cells."""
    rng = np.random.default_rng(seed)
    cells = np.argwhere(env.navigable)
    pick = rng.choice(len(cells), size=k, replace=False)
    return [tuple(int(v) for v in cells[i]) for i in pick]


def penalised(env, seed: int, factors: tuple[float, float, float] = (1.0, 2.0, 10.0)):  # type: ignore[no-untyped-def]
    """The model with caution (level 1) and avoided (level 2) discs at random, weighed by ``factors``."""
    from dataclasses import replace

    rng = np.random.default_rng(seed)
    rows, cols = np.indices(env.navigable.shape)
    level = np.zeros(env.navigable.shape, dtype=np.uint8)
    for lv in (1, 2, 1, 2):
        r0, c0, rad = rng.integers(0, rows.shape[0]), rng.integers(0, rows.shape[1]), rng.integers(3, 25)
        level[(rows - r0) ** 2 + (cols - c0) ** 2 < rad * rad] = lv
    return replace(env, penalty=level, factors=factors)
