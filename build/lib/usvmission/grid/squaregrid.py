"""
A square grid over the same plane, the baseline of the paper's Table 2.

Same interface as :class:`~usvmission.hexgrid.HexGrid` where the labelling and
search need it. For the same cell area as a hex of side ``s`` the square side is
``sqrt(3 sqrt(3) / 2) s`` (0.002 deg hex -> 0.0032 deg square, as in Table 2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.errors import GridError
from usvmission.geo import LocalFrame
from usvmission.grid.hexgrid import MAX_CELLS, GridExtent

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
#: Side of a square with the area of a unit hex.
EQUAL_AREA_FACTOR = math.sqrt(1.5 * math.sqrt(3.0))


@dataclass(frozen=True)
class SquareGrid(GridExtent):
    """Axis-aligned square cells; row 0 at the top, as the hex grid."""

    x0: float
    y0: float
    side: float
    nrows: int
    ncols: int
    frame: LocalFrame

    kind = 1

    def __post_init__(self) -> None:
        if not (math.isfinite(self.side) and self.side > 0):
            raise GridError(f"square side must be positive, got {self.side}")
        if self.nrows * self.ncols > MAX_CELLS:
            raise GridError(f"{self.nrows * self.ncols:.3g} cells is too many; use a larger side")

    @classmethod
    def covering(cls, bounds: tuple[float, float, float, float], side: float, frame: LocalFrame) -> SquareGrid:
        """The smallest grid covering ``bounds``."""
        xmin, ymin, xmax, ymax = bounds
        ncols = int(math.ceil((xmax - xmin) / side)) + 1
        nrows = int(math.ceil((ymax - ymin) / side)) + 1
        return cls(xmin - side * 0.75, ymax + side * 0.75, side, nrows + 1, ncols + 1, frame)

    @property
    def step(self) -> float:
        """Distance between 4-neighbour centres."""
        return self.side

    @property
    def cell_area(self) -> float:
        """Area of one cell."""
        return self.side**2

    def centre(self, row: npt.ArrayLike, col: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Centres of cells ``(row, col)``."""
        r = np.asarray(row, dtype=np.float64)
        c = np.asarray(col, dtype=np.float64)
        return self.x0 + self.side * (c + 0.5), self.y0 - self.side * (r + 0.5)

    def row_x0(self, row: npt.ArrayLike) -> FloatArray:
        """Centre x of column 0 in each row."""
        return np.full(np.shape(row), self.x0 + self.side / 2, dtype=np.float64)

    def cell_of(self, x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[IntArray, IntArray]:
        """Point -> ``(row, col)``."""
        col = np.floor((np.asarray(x, dtype=np.float64) - self.x0) / self.side).astype(np.int64)
        row = np.floor((self.y0 - np.asarray(y, dtype=np.float64)) / self.side).astype(np.int64)
        return row, col

    def bounds(self) -> tuple[float, float, float, float]:
        """Plane bounds of the whole grid (xmin, ymin, xmax, ymax)."""
        return self.x0, self.y0 - self.side * self.nrows, self.x0 + self.side * self.ncols, self.y0

    def vertex_offsets(self) -> FloatArray:
        """Corners relative to the centre, counter-clockwise."""
        h = self.side / 2
        return np.array([(h, -h), (h, h), (-h, h), (-h, -h)], dtype=np.float64)

    def polygons(self, row: npt.ArrayLike, col: npt.ArrayLike) -> npt.NDArray[np.object_]:
        """Shapely polygons of cells."""
        cx, cy = self.centre(np.ravel(row), np.ravel(col))
        h = self.side / 2
        return np.asarray(shapely.box(cx - h, cy - h, cx + h, cy + h), dtype=object)
