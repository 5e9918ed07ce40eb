"""
The weighted environment model (paper section 2.2, eq. 2).

A cell is unnavigable if any part of it touches unnavigable area, not only its
centre: it is navigable iff its centre is inside the navigable area N and no
edge of N crosses it (a cell that meets N's complement but has its centre in N
must be crossed by N's boundary, since a hex is connected).

Grid weight, eq. (2): ``w = 1 + n**2 / 4`` for a navigable cell with ``n``
unnavigable neighbours among its six (cells off the grid count as
unnavigable), 1.0 with none, and no weight (infinite) for an unnavigable cell.

Beyond the paper, two layers from the chart rules: a *penalty level* per cell
(0 none, 1 caution, 2 avoid: the cell's centre lies in such an area), which
multiplies the weight by the area policy's factor, and a *lane* per cell (0
none, else 1 + the index of a traffic-lane part), whose direction of traffic
the search and the smoothing respect. The search reads one byte per cell, the
*cost class* ``n + 9 * level``, and a table of its weights.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.charts.navigable import NavigableArea
from usvmission.grid import landmarks, raster
from usvmission.grid.hexgrid import (
    EVEN_ROW_NEIGHBOURS,
    NEIGHBOURS_BY_PARITY,
    ODD_ROW_NEIGHBOURS,
    HexGrid,
)
from usvmission.grid.raster import (
    clear_runs_kernel,
    fill_centres,
    mark_segments,
    ring_segments,
)
from usvmission.grid.squaregrid import SquareGrid
from usvmission.once import instance_lock, once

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
    penalty
        ``(nrows, ncols)`` uint8 penalty level (0 none, 1 caution, 2 avoid), or None for none at all.
    factors
        Weight multiplier of each penalty level.
    lane
        ``(nrows, ncols)`` uint8, 0 outside traffic lanes, else 1 + index into ``lane_dirs``; or None.
    lane_dirs
        ``(k, 2)`` unit vectors of the direction of traffic of each lane in the grid's plane.
    landmark_count
        Landmarks for the search's bound (:attr:`landmarks`); None for the rule by grid size.
    """

    grid: Grid
    navigable: npt.NDArray[np.bool_]
    blocked_neighbours: npt.NDArray[np.uint8]
    timings_s: dict[str, float] = field(default_factory=dict, compare=False)
    penalty: npt.NDArray[np.uint8] | None = field(default=None, compare=False)
    factors: tuple[float, float, float] = (1.0, 2.0, 10.0)
    lane: npt.NDArray[np.uint8] | None = field(default=None, compare=False)
    lane_dirs: npt.NDArray[np.float64] = field(default_factory=lambda: np.zeros((1, 2)), compare=False)
    landmark_count: int | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        if self.lane is not None and self.lane.size and int(self.lane.max()) >= len(self.lane_dirs):
            raise ValueError(f"lane index {int(self.lane.max())} has no direction: lane_dirs has {len(self.lane_dirs)} "
                             "rows (row 0 is 'no lane')")

    @once
    def cost_class(self) -> npt.NDArray[np.uint8]:
        """One byte per cell for the search: ``n + 9 * penalty level``."""
        if self.penalty is None:
            return self.blocked_neighbours
        return (self.blocked_neighbours + np.uint8(9) * self.penalty).astype(np.uint8)

    @once
    def cost_table(self) -> npt.NDArray[np.float64]:
        """Weight of each cost class."""
        return np.concatenate([WEIGHT_TABLE * f for f in self.factors])

    @once
    def lanes(self) -> npt.NDArray[np.uint8]:
        """The lane layer (all zero when there is none: a 1x1 array the kernels broadcast as 'no lanes')."""
        return self.lane if self.lane is not None else np.zeros((1, 1), dtype=np.uint8)

    @once
    def clear_runs(self) -> npt.NDArray[np.uint8]:
        """Per cell, the run of clear cells (navigable, cost class 0, no lane) from it rightwards (<= 255)."""
        out = np.empty(self.navigable.shape, dtype=np.uint8)
        clear_runs_kernel(self.navigable, self.cost_class, self.lanes, out)
        return out

    @once
    def clear_blocks(self) -> npt.NDArray[np.bool_]:
        """Per 16 x 16 block of cells, whether all are clear (see :func:`~usvmission.grid.raster.clear_blocks`)."""
        return raster.clear_blocks(self.clear_runs)

    @property
    def penalty_depth(self) -> tuple[npt.NDArray[np.uint16], npt.NDArray[np.float64]]:
        """
        For the search's heuristic where whole regions are penalised: per penalty level k present, each navigable
        cell's steps through navigable cells of level >= k to the nearest navigable cell below level k
        (``(L, nrows, ncols)`` uint16; 0 below level k and off the water), and the weight every step inside level
        >= k adds at least (``(L,)``). Empty (L = 0) without penalties or on a square grid.

        A path from v to g keeps its first ``depth(v) - 1`` and its last ``depth(g)`` steps inside level k, so it
        pays at least ``D + sum_k add_k min(D, depth_k(v) - 1 + depth_k(g))``: an admissible, consistent
        heuristic that stays tight when the start and goal both lie deep inside an avoided area.
        """
        return self.penalty_depth_upto(len(self.factors))

    def penalty_depth_upto(self, level: int) -> tuple[npt.NDArray[np.uint16], npt.NDArray[np.float64]]:
        """:attr:`penalty_depth` for the levels up to ``level`` only (each level's field made once, when first
        asked for: 0.05-0.1 s a level at 1e7 cells)."""
        levels, depth, add, done = self._depth_store
        m = sum(1 for k in levels if k <= level)
        if not all(done[:m]):
            with instance_lock(self):  # one thread fills a level while the others wait: never two kernels in one array
                for i in range(m):
                    if not done[i]:
                        assert self.penalty is not None
                        raster.hex_depth_kernel(self.navigable & (self.penalty >= levels[i]), self.navigable,
                                                NEIGHBOURS_BY_PARITY, depth[i])
                        done[i] = True
        return depth[:m], add[:m]

    @property
    def penalty_levels(self) -> list[int]:
        """The penalty levels :attr:`penalty_depth` has a field for, in its order."""
        return self._depth_store[0]

    @once
    def _depth_store(self) -> tuple[list[int], npt.NDArray[np.uint16], npt.NDArray[np.float64], list[bool]]:
        """The levels the depth bound has, their fields (filled when first asked for), weights and state."""
        if self.penalty is None or not isinstance(self.grid, HexGrid):
            return [], np.zeros((0, 1, 1), dtype=np.uint16), np.zeros(0, dtype=np.float64), []
        floor = [min(self.factors[k:]) for k in range(len(self.factors))]
        levels = [k for k in range(1, len(self.factors)) if floor[k] > floor[k - 1] and (self.penalty >= k).any()]
        depth = np.empty((len(levels), *self.navigable.shape), dtype=np.uint16)
        add = np.array([floor[k] - floor[k - 1] for k in levels], dtype=np.float64)
        return levels, depth, add, [False] * len(levels)

    @once
    def landmarks(self) -> landmarks.Landmarks | None:
        """
        Landmark cost fields for the search's bound round land (:mod:`~usvmission.grid.landmarks`): by default
        :data:`~usvmission.grid.landmarks.LANDMARKS` on a hex grid of ``MIN_CELLS`` to ``MAX_CELLS`` cells, none
        otherwise (or where the fields would not be exact). Made when first asked for (a Dijkstra over the
        water a landmark, about 0.9 s at 1e7 cells; :func:`~usvmission.grid.model.build_model` asks at once).
        """
        count = landmarks.default_count(self.navigable.size) if self.landmark_count is None else self.landmark_count
        if not count or not isinstance(self.grid, HexGrid):
            return None
        t0 = time.perf_counter()
        out = landmarks.place_landmarks(self.navigable, self.cost_class, self.cost_table, count)
        self.timings_s["landmarks"] = time.perf_counter() - t0
        return out

    @property
    def model_bytes_per_cell(self) -> float:
        """Bytes per cell of the model's layers (each distinct array once; clear runs and landmark fields once
        computed)."""
        marks = self.__dict__.get("landmarks")
        arrays = {id(a): a for a in (self.navigable, self.blocked_neighbours, self.penalty, self.lane,
                                    self.__dict__.get("cost_class"), self.__dict__.get("clear_runs"))
                  if a is not None and a.size == self.navigable.size}
        extra = marks.fields.nbytes if marks is not None else 0
        return (sum(a.nbytes for a in arrays.values()) + extra) / max(self.navigable.size, 1)

    @once
    def lane_cells(self) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Rows and columns of every cell in a traffic lane."""
        if self.lane is None:
            empty = np.empty(0, dtype=np.int64)
            return empty, empty
        rows, cols = np.nonzero(self.lane)
        return rows.astype(np.int64), cols.astype(np.int64)

    @property
    def directional(self) -> bool:
        """Whether any cell lies in a traffic lane (so a path and its reverse may differ)."""
        return self.lane is not None and bool(self.lane.any())

    @property
    def weight(self) -> npt.NDArray[np.float64]:
        """Weight per cell (eq. 2 times any area penalty), ``inf`` where unnavigable."""
        w = self.cost_table[self.cost_class]
        return np.where(self.navigable, w, np.inf)

    def weight_at(self, row: int, col: int) -> float:
        """Weight of one cell (``inf`` if unnavigable or off the grid)."""
        if not (0 <= row < self.grid.nrows and 0 <= col < self.grid.ncols) or not self.navigable[row, col]:
            return float("inf")
        return float(self.cost_table[self.cost_class[row, col]])

    def weights_at(self, rows: npt.NDArray[np.int64], cols: npt.NDArray[np.int64]) -> npt.NDArray[np.float64]:
        """Weights of navigable cells, vectorised."""
        return self.cost_table[self.cost_class[rows, cols]]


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


def _centres_in(grid: Grid, geom: shapely.Geometry) -> npt.NDArray[np.bool_]:
    clipped = shapely.clip_by_rect(geom, *_pad(grid.bounds(), grid.side * 2))
    return fill_centres(grid, clipped)


def penalty_levels(grid: Grid, area: NavigableArea) -> npt.NDArray[np.uint8] | None:
    """Penalty level per cell from the areas the policy avoids (2) or passes with caution (1)."""
    level = {"caution": 1, "avoid": 2}
    found = [(level[a.action], a.geometry) for a in area.areas if a.action in level]
    if not found:
        return None
    out = np.zeros(grid.shape, dtype=np.uint8)
    for lv, geom in sorted(found, key=lambda item: item[0]):
        out[_centres_in(grid, geom)] = lv
    return out


def lane_layer(grid: Grid, area: NavigableArea) -> tuple[npt.NDArray[np.uint8] | None, npt.NDArray[np.float64]]:
    """Lane index per cell (1-based) and the lanes' directions of traffic as plane unit vectors."""
    if not area.lanes:
        return None, np.zeros((1, 2))
    out = np.zeros(grid.shape, dtype=np.uint8)
    dirs = [(0.0, 0.0)]
    for k, lane in enumerate(area.lanes[:254]):
        a = math.radians(lane.orient_deg)
        dirs.append((math.sin(a), math.cos(a)))  # degrees true: x east, y north
        out[_centres_in(grid, lane.geometry)] = k + 1
    return out, np.array(dirs, dtype=np.float64)


def build_environment(area: NavigableArea, grid: Grid, square_neighbours: int = 8) -> EnvironmentModel:
    """Label every cell of ``grid`` against ``area``, weight it by eq. (2) and lay the penalties and lanes."""
    t0 = time.perf_counter()
    navigable = label_cells(grid, area.water)
    t1 = time.perf_counter()
    blocked = count_blocked_neighbours(grid, navigable, square_neighbours)
    t2 = time.perf_counter()
    penalty = penalty_levels(grid, area)
    lane, dirs = lane_layer(grid, area)
    t3 = time.perf_counter()
    factors = (1.0, area.policy.caution_factor, area.policy.avoid_factor)
    return EnvironmentModel(grid, navigable, blocked, {"label": t1 - t0, "weight": t2 - t1, "areas": t3 - t2},
                            penalty, factors, lane, dirs)
