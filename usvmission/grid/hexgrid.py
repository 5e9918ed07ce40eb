"""
The paper's hexagonal grid: pointy-top hexes in the "even-r" horizontal layout.

Cells are addressed by offset coordinates ``(row, col)`` for storage (dense
numpy arrays) and by cube coordinates ``(x, y, z)`` for the algorithms, as in
the paper's section 2.3:

* eq. (5), offset -> cube: ``x = col - (row + (row & 1)) / 2``, ``z = row``,
  ``y = -x - z``;
* eq. (4), cube -> offset: ``col = x + (z + (z & 1)) / 2``, ``row = z``;
* eq. (3): ``x + y + z = 0``;
* eq. (12): ``D(u, v) = (|dx| + |dy| + |dz|) / 2``.

Eq. (1) gives the centre of cell (row i, col j) with the origin O at the upper
left corner of the area and rows going down::

    x_c = x_o + sqrt(3)/2 s + sqrt(3)/2 s * ((i + 1) mod 2) + sqrt(3) s j
    y_c = y_o - s - 1.5 s i

The paper prints ``(i mod 2)`` there, which shifts the *odd* rows right (the
"odd-r" layout) and contradicts its own even-r conversions (4)/(5): with it,
cube neighbours would not be geometric neighbours. We shift the even rows, so
that eq. (1), (4), (5) and (12) agree (checked by the tests: every cube
neighbour's centre lies exactly ``sqrt(3) s`` away).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.errors import GridError
from usvmission.geo import LocalFrame

IntArray = npt.NDArray[np.int64]
FloatArray = npt.NDArray[np.float64]
SQRT3 = math.sqrt(3.0)
#: Hard cap on the cell count (int32 search stamps); the practical limit is memory (grid.memory).
MAX_CELLS = 2_000_000_000

#: The six cube directions (dx, dy, dz), counter-clockwise from east.
CUBE_DIRECTIONS = np.array(
    [(1, -1, 0), (1, 0, -1), (0, 1, -1), (-1, 1, 0), (-1, 0, 1), (0, -1, 1)], dtype=np.int64
)
#: Offset neighbours (drow, dcol) of an even row and of an odd row, in CUBE_DIRECTIONS order.
EVEN_ROW_NEIGHBOURS = np.array([(0, 1), (-1, 1), (-1, 0), (0, -1), (1, 0), (1, 1)], dtype=np.int64)
ODD_ROW_NEIGHBOURS = np.array([(0, 1), (-1, 0), (-1, -1), (0, -1), (1, -1), (1, 0)], dtype=np.int64)
#: Both tables by row parity, ``(2, 6, 2)``: the ``offs`` the grid kernels take.
NEIGHBOURS_BY_PARITY = np.ascontiguousarray(np.stack([EVEN_ROW_NEIGHBOURS, ODD_ROW_NEIGHBOURS]))


def offset_to_cube(row: npt.ArrayLike, col: npt.ArrayLike) -> tuple[IntArray, IntArray, IntArray]:
    """
    Eq. (5): even-r offset coordinates to cube coordinates.

    Examples
    --------
    >>> [int(v) for v in offset_to_cube(3, 4)]
    [2, -5, 3]
    """
    r = np.asarray(row, dtype=np.int64)
    c = np.asarray(col, dtype=np.int64)
    x = c - (r + (r & 1)) // 2
    z = r
    return x, -x - z, z


def cube_to_offset(x: npt.ArrayLike, y: npt.ArrayLike, z: npt.ArrayLike) -> tuple[IntArray, IntArray]:
    """Eq. (4): cube coordinates to even-r offset ``(row, col)``."""
    xa = np.asarray(x, dtype=np.int64)
    za = np.asarray(z, dtype=np.int64)
    return za, xa + (za + (za & 1)) // 2


def cube_distance(a: tuple[npt.ArrayLike, ...], b: tuple[npt.ArrayLike, ...]) -> IntArray:
    """Eq. (12): the hex distance between cube coordinates ``a`` and ``b``, in cells."""
    dx = np.abs(np.asarray(a[0]) - np.asarray(b[0]))
    dy = np.abs(np.asarray(a[1]) - np.asarray(b[1]))
    dz = np.abs(np.asarray(a[2]) - np.asarray(b[2]))
    return np.asarray((dx + dy + dz) // 2, dtype=np.int64)


def offset_distance(r1: npt.ArrayLike, c1: npt.ArrayLike, r2: npt.ArrayLike, c2: npt.ArrayLike) -> IntArray:
    """Hex distance between offset cells, through eq. (5) and eq. (12)."""
    return cube_distance(offset_to_cube(r1, c1), offset_to_cube(r2, c2))


def cube_round(qf: FloatArray, rf: FloatArray) -> tuple[IntArray, IntArray]:
    """Round fractional axial ``(x, z)`` to the cube cell containing the point."""
    xf, zf = np.asarray(qf), np.asarray(rf)
    yf = -xf - zf
    rx, ry, rz = np.round(xf), np.round(yf), np.round(zf)
    dx, dy, dz = np.abs(rx - xf), np.abs(ry - yf), np.abs(rz - zf)
    fix_x = (dx > dy) & (dx > dz)
    fix_z = ~fix_x & ~(dy > dz)
    rx = np.where(fix_x, -ry - rz, rx)
    rz = np.where(fix_z, -rx - ry, rz)
    return rx.astype(np.int64), rz.astype(np.int64)


class GridExtent:
    """What every grid (hex or square) offers from its row and column counts."""

    nrows: int
    ncols: int

    @property
    def shape(self) -> tuple[int, int]:
        """``(nrows, ncols)``."""
        return self.nrows, self.ncols

    @property
    def size(self) -> int:
        """Number of cells."""
        return self.nrows * self.ncols

    def contains(self, row: npt.ArrayLike, col: npt.ArrayLike) -> npt.NDArray[np.bool_]:
        """Whether ``(row, col)`` lies on the grid."""
        r, c = np.asarray(row), np.asarray(col)
        return np.asarray((r >= 0) & (r < self.nrows) & (c >= 0) & (c < self.ncols))


@dataclass(frozen=True)
class HexGrid(GridExtent):
    """
    A rectangle of even-r pointy-top hexes laid on a plane.

    Parameters
    ----------
    x0, y0
        Upper-left corner O of the area, in plane units.
    side
        Hex side length ``size`` in plane units (metres or degrees).
    nrows, ncols
        Grid extent.
    frame
        The plane the grid lies on.
    """

    x0: float
    y0: float
    side: float
    nrows: int
    ncols: int
    frame: LocalFrame

    kind = 0  # hex; SquareGrid has kind 1

    def __post_init__(self) -> None:
        if not (math.isfinite(self.side) and self.side > 0):
            raise GridError(f"hex side must be positive, got {self.side}")
        if self.nrows < 1 or self.ncols < 1:
            raise GridError("grid must have at least one cell")
        if self.nrows * self.ncols > MAX_CELLS:
            raise GridError(
                f"{self.nrows * self.ncols:.3g} cells is too many for this area (limit {MAX_CELLS:.0e}); "
                "use a larger hex side"
            )

    @classmethod
    def covering(cls, bounds: tuple[float, float, float, float], side: float, frame: LocalFrame) -> HexGrid:
        """The smallest grid whose cells' centres cover ``bounds`` (xmin, ymin, xmax, ymax)."""
        xmin, ymin, xmax, ymax = bounds
        if not all(math.isfinite(v) for v in bounds) or xmax <= xmin or ymax <= ymin:
            raise GridError(f"grid bounds {bounds} are empty or not finite")
        if not (math.isfinite(side) and side > 0):
            raise GridError(f"hex side must be positive, got {side}")
        ncols = int(math.ceil((xmax - xmin) / (SQRT3 * side))) + 2
        nrows = int(math.ceil((ymax - ymin) / (1.5 * side))) + 1
        if float(ncols) * float(nrows) > MAX_CELLS:
            raise GridError(
                f"hex side {side:g} {frame.unit} gives {float(ncols) * nrows:.3g} cells over this area "
                f"(limit {MAX_CELLS:.0e}); use a larger hex side"
            )
        # a quarter-cell offset keeps cell edges off the box edges (no degenerate touching)
        return cls(xmin - SQRT3 * side * 0.75, ymax + side * 0.75, side, nrows, ncols, frame)

    @property
    def step(self) -> float:
        """Distance between neighbouring centres, ``sqrt(3) * side``."""
        return SQRT3 * self.side

    @property
    def cell_area(self) -> float:
        """Area of one hex, ``3 sqrt(3) / 2 * side**2``."""
        return 1.5 * SQRT3 * self.side**2

    def centre(self, row: npt.ArrayLike, col: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Eq. (1): centres of cells ``(row, col)``."""
        r = np.asarray(row, dtype=np.int64)
        c = np.asarray(col, dtype=np.int64)
        s = self.side
        x = self.x0 + SQRT3 / 2 * s + SQRT3 / 2 * s * ((r + 1) % 2) + SQRT3 * s * c
        y = self.y0 - s - 1.5 * s * r
        return x.astype(np.float64), y.astype(np.float64)

    def row_x0(self, row: npt.ArrayLike) -> FloatArray:
        """Centre x of column 0 in each row."""
        r = np.asarray(row, dtype=np.int64)
        return np.asarray(self.x0 + SQRT3 / 2 * self.side * (1 + (r + 1) % 2), dtype=np.float64)

    def cell_of(self, x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[IntArray, IntArray]:
        """Point -> cell: the ``(row, col)`` of the hex containing each point (may be off the grid)."""
        s = self.side
        rf = (self.y0 - s - np.asarray(y, dtype=np.float64)) / (1.5 * s)
        qf = (np.asarray(x, dtype=np.float64) - self.x0 - SQRT3 * s) / (SQRT3 * s) - rf / 2
        cx, cz = cube_round(qf, rf)
        return cube_to_offset(cx, -cx - cz, cz)

    def neighbours(self, row: int, col: int) -> list[tuple[int, int]]:
        """The six neighbours of a cell (those on the grid), in CUBE_DIRECTIONS order."""
        table = ODD_ROW_NEIGHBOURS if row & 1 else EVEN_ROW_NEIGHBOURS
        out = [(row + int(dr), col + int(dc)) for dr, dc in table]
        return [(r, c) for r, c in out if 0 <= r < self.nrows and 0 <= c < self.ncols]

    def vertex_offsets(self) -> FloatArray:
        """The six corners of a hex relative to its centre (pointy top), counter-clockwise."""
        ang = np.deg2rad(30.0 + 60.0 * np.arange(6))
        return np.column_stack([self.side * np.cos(ang), self.side * np.sin(ang)])

    def polygons(self, row: npt.ArrayLike, col: npt.ArrayLike) -> npt.NDArray[np.object_]:
        """Shapely polygons of cells ``(row, col)`` in the plane."""
        cx, cy = self.centre(np.ravel(row), np.ravel(col))
        off = self.vertex_offsets()
        ring = np.stack([cx[:, None] + off[None, :, 0], cy[:, None] + off[None, :, 1]], axis=-1)
        return np.asarray(shapely.polygons(ring), dtype=object)

    def bounds(self) -> tuple[float, float, float, float]:
        """Plane bounds of the whole grid (xmin, ymin, xmax, ymax)."""
        s = self.side
        return (self.x0, self.y0 - s * (2 + 1.5 * (self.nrows - 1)), self.x0 + SQRT3 * s * (self.ncols + 0.5), self.y0)
