"""
The weighted environment model (paper section 2.2, eq. 2).

A cell is unnavigable if any part of it touches unnavigable area, not only its
centre: it is navigable iff its centre is inside the navigable area N and no
edge of N crosses it (a cell that meets N's complement but has its centre in N
must be crossed by N's boundary, since a hex is connected).

Grid weight, eq. (2): ``w = 1 + n**2 / 4`` for a navigable cell with ``n``
unnavigable neighbours among its six (cells off the grid count as
unnavigable), 1.0 with none, and no weight (infinite) for an unnavigable cell.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.charts.navigable import NavigableArea
from usvmission.grid.hexgrid import EVEN_ROW_NEIGHBOURS, ODD_ROW_NEIGHBOURS, HexGrid
from usvmission.grid.raster import fill_centres, mark_segments, ring_segments
from usvmission.grid.squaregrid import SquareGrid

Grid = HexGrid | SquareGrid
#: Weight of a navigable cell by its number of unnavigable neighbours (0..8).
WEIGHT_TABLE = np.array([1.0 + n * n / 4.0 for n in range(9)], dtype=np.float64)
SQUARE4 = np.array([(0, 1), (-1, 0), (0, -1), (1, 0)], dtype=np.int64)
SQUARE8 = np.array([(0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (1, 0), (1, 1)], dtype=np.int64)


@dataclass(frozen=True)
class EnvironmentModel:
    """
    Navigable labels and eq. (2) weights on a grid.

    Attributes
    ----------
    navigable
        ``(nrows, ncols)`` bool.
    blocked_neighbours
        ``(nrows, ncols)`` uint8, the ``n`` of eq. (2).
    """

    grid: Grid
    navigable: npt.NDArray[np.bool_]
    blocked_neighbours: npt.NDArray[np.uint8]
    timings_s: dict[str, float] = field(default_factory=dict, compare=False)

    @property
    def weight(self) -> npt.NDArray[np.float64]:
        """Eq. (2) weight per cell, ``inf`` where unnavigable."""
        w = WEIGHT_TABLE[self.blocked_neighbours]
        return np.where(self.navigable, w, np.inf)

    def weight_at(self, row: int, col: int) -> float:
        """Weight of one cell (``inf`` if unnavigable or off the grid)."""
        if not (0 <= row < self.grid.nrows and 0 <= col < self.grid.ncols) or not self.navigable[row, col]:
            return float("inf")
        return float(WEIGHT_TABLE[self.blocked_neighbours[row, col]])


def label_cells(grid: Grid, water: shapely.Geometry) -> npt.NDArray[np.bool_]:
    """Cells lying wholly inside ``water``: centre inside and not crossed by its boundary."""
    clipped = shapely.clip_by_rect(water, *_pad(grid.bounds(), grid.side * 2))
    inside = fill_centres(grid, clipped)
    touched = mark_segments(grid, ring_segments(clipped))
    return inside & ~touched


def _pad(b: tuple[float, float, float, float], d: float) -> tuple[float, float, float, float]:
    return b[0] - d, b[1] - d, b[2] + d, b[3] + d


def count_blocked_neighbours(grid: Grid, navigable: npt.NDArray[np.bool_], square_neighbours: int = 8) -> npt.NDArray[np.uint8]:
    """The ``n`` of eq. (2): unnavigable neighbours per cell, off-grid neighbours counted as unnavigable."""
    nrows, ncols = navigable.shape
    blocked = np.ones((nrows + 2, ncols + 2), dtype=np.uint8)
    blocked[1:-1, 1:-1] = ~navigable
    count = np.zeros((nrows, ncols), dtype=np.uint8)
    if isinstance(grid, HexGrid):
        tables = ((0, EVEN_ROW_NEIGHBOURS), (1, ODD_ROW_NEIGHBOURS))
    else:
        table = SQUARE8 if square_neighbours == 8 else SQUARE4
        tables = ((0, table), (1, table))
    for parity, offsets in tables:
        rows = np.arange(parity, nrows, 2)
        for dr, dc in offsets:
            count[rows, :] += blocked[rows + 1 + dr, 1 + dc : 1 + dc + ncols]
    return count


def build_environment(area: NavigableArea, grid: Grid, square_neighbours: int = 8) -> EnvironmentModel:
    """Label every cell of ``grid`` against ``area`` and weight it by eq. (2)."""
    t0 = time.perf_counter()
    navigable = label_cells(grid, area.water)
    t1 = time.perf_counter()
    blocked = count_blocked_neighbours(grid, navigable, square_neighbours)
    t2 = time.perf_counter()
    return EnvironmentModel(grid, navigable, blocked, {"label": t1 - t0, "weight": t2 - t1})
