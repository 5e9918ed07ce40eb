"""
Compiled kernels that lay geometry onto a grid (hex or square).

Two exact operations, both without a Python object per cell:

* :func:`fill_centres` - which cell centres lie inside a set of polygon rings
  (even-odd scanline over the rings' edges);
* :func:`segment_cells` / :func:`mark_segments` - which cells a line segment
  touches, by the separating-axis test between the segment and each candidate
  cell polygon (touching counts).

A grid is passed as ``(kind, x0, y0, side, nrows, ncols)`` with kind 0 for the
even-r hex grid and 1 for the square grid.
"""

from __future__ import annotations

import math
from typing import Protocol

import numba
import numpy as np
import numpy.typing as npt
import shapely

SQRT3 = math.sqrt(3.0)
FloatArray = npt.NDArray[np.float64]


class GridLike(Protocol):
    """What the kernels need of a grid (read-only attributes)."""

    @property
    def kind(self) -> int: ...
    @property
    def x0(self) -> float: ...
    @property
    def y0(self) -> float: ...
    @property
    def side(self) -> float: ...
    @property
    def nrows(self) -> int: ...
    @property
    def ncols(self) -> int: ...


def grid_params(grid: GridLike) -> tuple[int, float, float, float, int, int]:
    """The flat tuple the kernels take."""
    return int(grid.kind), float(grid.x0), float(grid.y0), float(grid.side), int(grid.nrows), int(grid.ncols)


@numba.njit(cache=True, inline="always")
def row_y(kind: int, y0: float, s: float, i: int) -> float:
    if kind == 0:
        return y0 - s - 1.5 * s * i
    return y0 - s * (i + 0.5)


@numba.njit(cache=True, inline="always")
def col_x0(kind: int, x0: float, s: float, i: int) -> float:
    if kind == 0:
        return x0 + SQRT3 / 2 * s * (1 + (i + 1) % 2)
    return x0 + 0.5 * s


@numba.njit(cache=True, inline="always")
def col_step(kind: int, s: float) -> float:
    return SQRT3 * s if kind == 0 else s


@numba.njit(cache=True, inline="always")
def _row_pitch(kind: int, s: float) -> float:
    return 1.5 * s if kind == 0 else s


@numba.njit(cache=True, inline="always")
def _row_top(kind: int, s: float) -> float:
    """Distance from the top of the grid box to row 0's centre."""
    return s if kind == 0 else 0.5 * s


@numba.njit(cache=True, inline="always")
def _hits(kind: int, s: float, cx: float, cy: float, x1: float, y1: float, x2: float, y2: float, tol: float) -> bool:
    """
    Separating-axis test: does segment (x1,y1)-(x2,y2) meet the cell centred at (cx, cy)?

    ``tol`` > 0 counts touching (and near-touching) as meeting; ``tol`` < 0 needs a true overlap.
    """
    eps = tol * s
    if kind == 0:
        a = SQRT3 / 2 * s
        for k in range(3):
            if k == 0:
                nx, ny = 1.0, 0.0
            elif k == 1:
                nx, ny = 0.5, SQRT3 / 2
            else:
                nx, ny = -0.5, SQRT3 / 2
            p1 = x1 * nx + y1 * ny
            p2 = x2 * nx + y2 * ny
            c = cx * nx + cy * ny
            if max(p1, p2) < c - a - eps or min(p1, p2) > c + a + eps:
                return False
    else:
        h = 0.5 * s
        if max(x1, x2) < cx - h - eps or min(x1, x2) > cx + h + eps:
            return False
        if max(y1, y2) < cy - h - eps or min(y1, y2) > cy + h + eps:
            return False
    mx = -(y2 - y1)
    my = x2 - x1
    norm = math.sqrt(mx * mx + my * my)
    if norm == 0.0:
        return True
    mx /= norm
    my /= norm
    d = (cx - x1) * mx + (cy - y1) * my
    if kind == 0:  # vertices at (+-sqrt3/2, +-1/2) s and (0, +-1) s
        a = SQRT3 / 2 * mx
        sup = s * max(abs(a + 0.5 * my), abs(a - 0.5 * my), abs(my))
    else:
        sup = 0.5 * s * (abs(mx) + abs(my))
    return abs(d) <= sup + eps


@numba.njit(cache=True, inline="always")
def _x_extent(x1: float, y1: float, x2: float, y2: float, blo: float, bhi: float) -> tuple[float, float]:
    """The x-range of the segment inside the band blo <= y <= bhi."""
    if y1 == y2:
        return min(x1, x2), max(x1, x2)
    t_a = (blo - y1) / (y2 - y1)
    t_b = (bhi - y1) / (y2 - y1)
    ta = max(0.0, min(t_a, t_b))
    tb = min(1.0, max(t_a, t_b))
    xa = x1 + ta * (x2 - x1)
    xb = x1 + tb * (x2 - x1)
    return (xa, xb) if xa <= xb else (xb, xa)


@numba.njit(cache=True, inline="always")
def _row_span(kind: int, y0: float, s: float, y1: float, y2: float) -> tuple[float, float, int, int]:
    """A cell's half height and half width, and the rows (a row either side to spare) a segment can touch."""
    half_h = s if kind == 0 else 0.5 * s
    half_w = SQRT3 / 2 * s if kind == 0 else 0.5 * s
    pitch = _row_pitch(kind, s)
    top = _row_top(kind, s)
    i_lo = int(math.floor((y0 - top - max(y1, y2) - half_h) / pitch)) - 1
    i_hi = int(math.ceil((y0 - top - min(y1, y2) + half_h) / pitch)) + 1
    return half_h, half_w, i_lo, i_hi


@numba.njit(cache=True)
def segment_cells_kernel(
    kind: int, x0: float, y0: float, s: float, x1: float, y1: float, x2: float, y2: float, tol: float
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """All cells (rows, cols; possibly off the grid) that a segment touches."""
    half_h, half_w, i_lo, i_hi = _row_span(kind, y0, s, y1, y2)
    dx = col_step(kind, s)
    ylo = min(y1, y2)
    yhi = max(y1, y2)
    cap = 16
    rows = np.empty(cap, dtype=np.int64)
    cols = np.empty(cap, dtype=np.int64)
    n = 0
    for i in range(i_lo, i_hi + 1):
        cy = row_y(kind, y0, s, i)
        blo = cy - half_h
        bhi = cy + half_h
        if yhi < blo or ylo > bhi:
            continue
        xa, xb = _x_extent(x1, y1, x2, y2, blo, bhi)  # x-extent of the segment inside this row's band
        cx0 = col_x0(kind, x0, s, i)
        j_lo = int(math.floor((xa - half_w - cx0) / dx))
        j_hi = int(math.ceil((xb + half_w - cx0) / dx))
        for j in range(j_lo, j_hi + 1):
            cx = cx0 + dx * j
            if _hits(kind, s, cx, cy, x1, y1, x2, y2, tol):
                if n == cap:
                    cap *= 2
                    nr = np.empty(cap, dtype=np.int64)
                    nc = np.empty(cap, dtype=np.int64)
                    nr[:n] = rows[:n]
                    nc[:n] = cols[:n]
                    rows, cols = nr, nc
                rows[n] = i
                cols[n] = j
                n += 1
    return rows[:n], cols[:n]


@numba.njit(cache=True, inline="always")
def against_lane(k: int, lane_dirs: FloatArray, dx: float, dy: float) -> bool:
    """Whether a move (dx, dy) in lane ``k`` (0: none) runs more than 90 degrees against its traffic."""
    if k == 0:
        return False
    return bool(dx * lane_dirs[k, 0] + dy * lane_dirs[k, 1] < -1e-9 * (abs(dx) + abs(dy)))


@numba.njit(cache=True, nogil=True)
def clear_runs_kernel(nav: npt.NDArray[np.bool_], ncls: npt.NDArray[np.uint8], lane: npt.NDArray[np.uint8],
                      out: npt.NDArray[np.uint8]) -> None:
    """
    ``out[i, j]``: how many cells from (i, j) rightwards in row i are *clear* (navigable, cost class 0, no
    lane), capped at 255; 0 where (i, j) itself is not clear. Segment scans skip clear runs untested.
    """
    nrows, ncols = nav.shape
    has_lanes = lane.shape[0] == nrows and lane.shape[1] == ncols
    for i in range(nrows):
        run = 0
        for j in range(ncols - 1, -1, -1):
            clear = nav[i, j] and ncls[i, j] == 0 and (not has_lanes or lane[i, j] == 0)
            run = min(run + 1, 255) if clear else 0
            out[i, j] = run


#: Rows and columns of a block of :func:`clear_blocks`.
BLOCK = 16


def clear_blocks(runs: npt.NDArray[np.uint8]) -> npt.NDArray[np.bool_]:
    """Per BLOCK x BLOCK block of cells (the last ones cut at the grid's edge), whether every cell is clear."""
    nrows, ncols = runs.shape
    starts = np.arange(0, ncols, BLOCK)
    need = np.minimum(BLOCK, ncols - starts).astype(np.uint8)
    row_ok = runs[:, starts] >= need[None, :]
    nb = -(-nrows // BLOCK)
    padded = np.ones((nb * BLOCK, starts.size), dtype=bool)
    padded[:nrows] = row_ok
    out: npt.NDArray[np.bool_] = np.asarray(padded.reshape(nb, BLOCK, starts.size).all(axis=1))
    return out


@numba.njit(cache=True, nogil=True)
def segment_worst_kernel(
    nav: npt.NDArray[np.bool_], ncls: npt.NDArray[np.uint8], wtable: FloatArray, runs: npt.NDArray[np.uint8],
    blocks: npt.NDArray[np.bool_], lane: npt.NDArray[np.uint8], lane_dirs: FloatArray,
    kind: int, x0: float, y0: float, s: float, x1: float, y1: float, x2: float, y2: float, tol: float, limit: float,
) -> float:
    """
    Highest weight among the cells a segment touches (as :func:`segment_cells_kernel` finds them).

    inf if one is unnavigable, off the grid or a lane cell the segment runs against. Stops early once the
    weight found exceeds ``limit``. Clear cells (weight ``wtable[0]``) are never tested one by one: a
    band of BLOCK rows whose cells near the segment all lie in clear blocks is passed at once, and within
    a row a run of clear cells is skipped, so a test costs the blocks it crosses plus the cells that are
    not clear.
    """
    nrows, ncols = nav.shape
    has_lanes = lane.shape[0] == nrows and lane.shape[1] == ncols
    half_h, half_w, i_lo, i_hi = _row_span(kind, y0, s, y1, y2)
    dx = col_step(kind, s)
    ylo = min(y1, y2)
    yhi = max(y1, y2)
    worst = 0.0
    base = wtable[0]
    cmin = min(col_x0(kind, x0, s, 0), col_x0(kind, x0, s, 1))
    cmax = max(col_x0(kind, x0, s, 0), col_x0(kind, x0, s, 1))
    i = i_lo
    while i <= i_hi:
        if i >= 0 and i % BLOCK == 0 and i + BLOCK - 1 <= min(i_hi, nrows - 1):
            band_lo = row_y(kind, y0, s, i + BLOCK - 1) - half_h
            band_hi = row_y(kind, y0, s, i) + half_h
            if yhi < band_lo or ylo > band_hi:
                i += BLOCK
                continue
            xa, xb = _x_extent(x1, y1, x2, y2, band_lo, band_hi)
            ja = int(math.floor((xa - half_w - cmax) / dx))
            jb = int(math.ceil((xb + half_w - cmin) / dx))
            if 0 <= ja and jb < ncols:
                all_clear = True
                bi = i // BLOCK
                for bj in range(ja // BLOCK, jb // BLOCK + 1):
                    if not blocks[bi, bj]:
                        all_clear = False
                        break
                if all_clear:
                    if base > worst:
                        worst = base
                    i += BLOCK
                    continue
        cy = row_y(kind, y0, s, i)
        blo = cy - half_h
        bhi = cy + half_h
        if yhi < blo or ylo > bhi:
            i += 1
            continue
        xa, xb = _x_extent(x1, y1, x2, y2, blo, bhi)
        cx0 = col_x0(kind, x0, s, i)
        j_lo = int(math.floor((xa - half_w - cx0) / dx))
        j_hi = int(math.ceil((xb + half_w - cx0) / dx))
        j = j_lo
        while j <= j_hi:
            inside = 0 <= i < nrows and 0 <= j < ncols
            if inside and runs[i, j] > 0:
                if base > worst:
                    worst = base  # skipped clear cells may or may not be touched: either way weight base
                j += runs[i, j]
                continue
            cx = cx0 + dx * j
            if _hits(kind, s, cx, cy, x1, y1, x2, y2, tol):
                if not inside or not nav[i, j]:
                    return np.inf
                if has_lanes and against_lane(lane[i, j], lane_dirs, x2 - x1, y2 - y1):
                    return np.inf
                w = float(wtable[ncls[i, j]])
                if w > worst:
                    worst = w
                    if worst > limit:
                        return worst
            j += 1
        i += 1
    return worst


@numba.njit(cache=True)
def mark_segments_kernel(
    mask: npt.NDArray[np.bool_], kind: int, x0: float, y0: float, s: float, segs: FloatArray, tol: float
) -> None:
    """Set ``mask`` on every grid cell any of ``segs`` (m x 4) touches."""
    nrows, ncols = mask.shape
    for k in range(segs.shape[0]):
        rows, cols = segment_cells_kernel(kind, x0, y0, s, segs[k, 0], segs[k, 1], segs[k, 2], segs[k, 3], tol)
        for t in range(rows.size):
            r = rows[t]
            c = cols[t]
            if 0 <= r < nrows and 0 <= c < ncols:
                mask[r, c] = True


@numba.njit(cache=True)
def fill_centres_kernel(
    mask: npt.NDArray[np.bool_], kind: int, x0: float, y0: float, s: float, segs: FloatArray
) -> None:
    """Even-odd fill: set ``mask`` where the cell centre is inside the rings given as edges ``segs``."""
    nrows, ncols = mask.shape
    pitch = _row_pitch(kind, s)
    top = _row_top(kind, s)
    dx = col_step(kind, s)
    counts = np.zeros(nrows + 1, dtype=np.int64)
    for k in range(segs.shape[0]):
        ya, yb = segs[k, 1], segs[k, 3]
        lo, hi = min(ya, yb), max(ya, yb)
        i_a = max(0, int(math.ceil((y0 - top - hi) / pitch)) - 1)
        i_b = min(nrows - 1, int(math.floor((y0 - top - lo) / pitch)) + 1)
        for i in range(i_a, i_b + 1):
            cy = row_y(kind, y0, s, i)
            if (ya <= cy < yb) or (yb <= cy < ya):
                counts[i + 1] += 1
    for i in range(nrows):
        counts[i + 1] += counts[i]
    xs = np.empty(counts[nrows], dtype=np.float64)
    fill = counts[:-1].copy()
    for k in range(segs.shape[0]):
        xa, ya, xb, yb = segs[k, 0], segs[k, 1], segs[k, 2], segs[k, 3]
        lo, hi = min(ya, yb), max(ya, yb)
        i_a = max(0, int(math.ceil((y0 - top - hi) / pitch)) - 1)
        i_b = min(nrows - 1, int(math.floor((y0 - top - lo) / pitch)) + 1)
        for i in range(i_a, i_b + 1):
            cy = row_y(kind, y0, s, i)
            if (ya <= cy < yb) or (yb <= cy < ya):
                xs[fill[i]] = xa + (cy - ya) * (xb - xa) / (yb - ya)
                fill[i] += 1
    for i in range(nrows):
        row = np.sort(xs[counts[i] : counts[i + 1]])
        cx0 = col_x0(kind, x0, s, i)
        for p in range(0, row.size - 1, 2):
            j_a = max(0, int(math.ceil((row[p] - cx0) / dx)))
            j_b = min(ncols - 1, int(math.ceil((row[p + 1] - cx0) / dx)) - 1)
            for j in range(j_a, j_b + 1):
                mask[i, j] = True


def ring_segments(geometry: shapely.Geometry) -> FloatArray:
    """Every edge of every ring of a (multi)polygon as an ``(m, 4)`` array of x1, y1, x2, y2."""
    parts = shapely.get_parts(np.asarray([geometry], dtype=object))
    parts = parts[shapely.get_type_id(parts) == 3]
    if parts.size == 0:
        return np.empty((0, 4), dtype=np.float64)
    rings = shapely.get_rings(parts)
    coords, index = shapely.get_coordinates(rings, return_index=True)
    same = index[:-1] == index[1:]
    return np.ascontiguousarray(np.column_stack([coords[:-1][same], coords[1:][same]]), dtype=np.float64)


def fill_centres(grid: GridLike, geometry: shapely.Geometry) -> npt.NDArray[np.bool_]:
    """Cells whose centre lies inside a (multi)polygon."""
    kind, x0, y0, s, nrows, ncols = grid_params(grid)
    mask = np.zeros((nrows, ncols), dtype=np.bool_)
    segs = ring_segments(geometry)
    if segs.size:
        fill_centres_kernel(mask, kind, x0, y0, s, segs)
    return mask


def mark_segments(
    grid: GridLike, segs: FloatArray, mask: npt.NDArray[np.bool_] | None = None, tol: float = -1e-9
) -> npt.NDArray[np.bool_]:
    """Cells whose interior any of the segments (``(m, 4)`` array) crosses (``tol`` > 0: touches)."""
    kind, x0, y0, s, nrows, ncols = grid_params(grid)
    out = np.zeros((nrows, ncols), dtype=np.bool_) if mask is None else mask
    if len(segs):
        mark_segments_kernel(out, kind, x0, y0, s, np.ascontiguousarray(segs, dtype=np.float64), tol)
    return out


def segment_cells(
    grid: GridLike, x1: float, y1: float, x2: float, y2: float, tol: float = 1e-6
) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """``(rows, cols)`` of every cell a segment touches (conservatively), off-grid cells included."""
    kind, x0, y0, s, _, _ = grid_params(grid)
    return segment_cells_kernel(kind, x0, y0, s, float(x1), float(y1), float(x2), float(y2), tol)


@numba.njit(cache=True, nogil=True)
def hex_depth_kernel(inside: npt.NDArray[np.bool_], passable: npt.NDArray[np.bool_], offs: npt.NDArray[np.int64],
                     out: npt.NDArray[np.uint16]) -> None:
    """
    Per ``inside`` cell, the steps through ``inside`` cells to the nearest ``passable`` cell not inside (a
    breadth-first search from the inside cells next to one, through inside cells only); 0 elsewhere, 65535
    where none is reachable (capped there). Only the inside cells are visited after one scan of the grid.
    """
    nrows, ncols = inside.shape
    queue = np.empty(max(int(inside.sum()), 1), dtype=np.int64)
    head = 0
    tail = 0
    for r in range(nrows):
        par = r & 1
        for c in range(ncols):
            if not inside[r, c]:
                out[r, c] = 0
                continue
            out[r, c] = 65535
            for k in range(offs.shape[1]):
                vr = r + offs[par, k, 0]
                vc = c + offs[par, k, 1]
                if 0 <= vr < nrows and 0 <= vc < ncols and passable[vr, vc] and not inside[vr, vc]:
                    out[r, c] = 1
                    queue[tail] = r * ncols + c
                    tail += 1
                    break
    while head < tail:
        u = queue[head]
        head += 1
        ur = u // ncols
        uc = u % ncols
        du = out[ur, uc]
        if du >= 65534:
            continue
        par = ur & 1
        for k in range(offs.shape[1]):
            vr = ur + offs[par, k, 0]
            vc = uc + offs[par, k, 1]
            if vr < 0 or vr >= nrows or vc < 0 or vc >= ncols or not inside[vr, vc]:
                continue
            if out[vr, vc] > du + 1:
                out[vr, vc] = du + 1
                queue[tail] = vr * ncols + vc
                tail += 1

@numba.njit(cache=True, nogil=True)
def hex_ring_nearest(navigable: npt.NDArray[np.bool_], level: npt.NDArray[np.uint8], below: int, r0: int, c0: int,
                     cap: int) -> int:
    """
    The hex distance (even-r offset, eq. 5 and 12) from cell ``(r0, c0)`` to the nearest navigable cell whose
    ``level`` is below ``below``; ``cap`` if there is none nearer. Rows are searched outward from ``r0`` and
    stop once a row is as far as the best found, so only cells inside the grid and within ``cap`` are looked at.
    """
    nrows, ncols = navigable.shape
    x0 = c0 - (r0 + (r0 & 1)) // 2
    best = cap
    for dz in range(0, cap):
        if dz >= best:
            break
        for z in (r0 - dz, r0 + dz):
            if z < 0 or z >= nrows or (dz == 0 and z != r0 - dz):
                continue
            half = (z + (z & 1)) // 2
            lo = max(0, c0 - best - dz // 2 - 1)
            hi = min(ncols, c0 + best + dz // 2 + 2)
            for c in range(lo, hi):
                if navigable[z, c] and level[z, c] < below:
                    dx = c - half - x0
                    dzz = z - r0
                    d = (abs(dx) + abs(dzz) + abs(dx + dzz)) // 2
                    if d < best:
                        best = d
    return best
