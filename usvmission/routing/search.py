"""
Grid search: the paper's improved A* (section 3.1.2) and its baselines.

Sailing cost, eq. (13)/(16): ``G(u, v) = D(u, v) * w(v)``, one cell step times
the weight of the cell entered (``sqrt(2) * w`` for a square diagonal, eq. 9).

Heuristics (``method``):

* ``"improved"`` - eq. (14)/(17): ``h(i) = D(i, G0) * p(i)`` with the guidance
  value ``p(i) = 3 / (4 - sin(theta))``, theta the angle between the line from
  cell i to the goal and the line from start to goal. ``p`` is in [3/4, 1], so
  ``h <= D <= h*`` and the search stays admissible (eq. 18);
* ``"guided"`` (beyond the paper, the planner's default) - ``h = D``, and among
  open cells of equal ``f`` and equal ``D`` the one with the smaller guidance
  deviation ``sin(theta)`` first: the paper's aim (fewer ties, paths near the
  start-goal line) with a tight heuristic, so far fewer cells are expanded
  than with ``h = D p`` (``p <= 1`` weakens it);
* ``"hex"`` - traditional A* on the hex grid, ``h = D``;
* ``"dijkstra"`` - ``h = 0``;
* ``"square4"`` / ``"square8"`` - A* on a square grid (Manhattan / octile).

``"guided"`` and ``"hex"`` raise their bound, never above the cost left, where the model has more to say:
inside penalised areas (the penalty-depth bound, :attr:`~usvmission.grid.costs.EnvironmentModel.penalty_depth`)
and round land on large grids (the landmarks, :mod:`usvmission.grid.landmarks`).

Counters follow the paper's Table 2: *traversed* is the number of evaluation
values ``f`` computed, *extended* the number of nodes expanded.

The kernel is compiled with numba; neighbours are computed on the fly from the
dense label and weight arrays, so no explicit graph is ever built. Its state
lives in a reusable :class:`Workspace` (stamped arrays, nothing to clear
between queries).
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass
from typing import Literal

import numba
import numpy as np
import numpy.typing as npt

from usvmission.errors import NoPathError
from usvmission.grid import heap, raster
from usvmission.grid.costs import SQUARE4, SQUARE8, EnvironmentModel
from usvmission.grid.hexgrid import (
    NEIGHBOURS_BY_PARITY,
    HexGrid,
    offset_distance,
)
from usvmission.grid.raster import against_lane, col_step, col_x0, grid_params, row_y

Method = Literal["guided", "improved", "hex", "dijkstra", "square4", "square8"]
#: ``parent`` of the search's source.
ROOT = 255
_MODES = {"dijkstra": 0, "hex": 1, "improved": 2, "square4": 3, "square8": 4, "guided": 5}
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class GridPath:
    """A path of cells with its sailing cost and the search's counters."""

    rows: IntArray
    cols: IntArray
    cost: float
    traversed: int
    extended: int
    time_s: float

    @property
    def average(self) -> float:
        """Table 2's average times: traversed / extended."""
        return self.traversed / max(self.extended, 1)

    def __len__(self) -> int:
        return int(self.rows.size)


@numba.njit(cache=True, inline="always")
def _cube_d(r1: int, c1: int, r2: int, c2: int) -> float:
    x1 = c1 - (r1 + (r1 & 1)) // 2
    x2 = c2 - (r2 + (r2 & 1)) // 2
    dx = abs(x1 - x2)
    dz = abs(r1 - r2)
    dy = abs((-x1 - r1) - (-x2 - r2))
    return (dx + dy + dz) / 2.0


@numba.njit(cache=True, inline="always")
def _heuristic(mode: int, r: int, c: int, gr: int, gc: int, sin_ax: float, sin_ay: float,
               cx: float, cy: float, gx: float, gy: float) -> float:
    if mode == 0:
        return 0.0
    if mode == 1 or mode == 2 or mode == 5:
        d = _cube_d(r, c, gr, gc)
        if mode == 1 or mode == 5 or d == 0.0:
            return d
        lx = gx - cx
        ly = gy - cy
        norm = math.sqrt(lx * lx + ly * ly)
        sin_t = abs(lx * sin_ay - ly * sin_ax) / norm if norm > 0 else 0.0
        if sin_t > 1.0:
            sin_t = 1.0
        return d * 3.0 / (4.0 - sin_t)
    dr = abs(r - gr)
    dc = abs(c - gc)
    if mode == 3:
        return float(dr + dc)
    lo = min(dr, dc)
    hi = max(dr, dc)
    return hi + (math.sqrt(2.0) - 1.0) * lo


@numba.njit(cache=True, inline="always")
def _depth_term(n_depth: int, depth: npt.NDArray[np.uint16], add: npt.NDArray[np.float64], r: int, c: int,
                goal_depth: npt.NDArray[np.float64], d: float) -> float:
    """What the steps a path must take inside penalised levels add to the distance ``d`` (see penalty_depth)."""
    out = 0.0
    for k in range(n_depth):
        near = max(float(depth[k, r, c]) - 1.0, 0.0) + goal_depth[k]
        out += add[k] * min(d, near)
    return out


@numba.njit(cache=True, inline="always")
def _tie(mode: int, h: float, sin_ax: float, sin_ay: float, cx: float, cy: float, gx: float, gy: float) -> float:
    """Secondary heap key: h, and for "guided" h + 1e-3 sin(theta) (D is a whole number of cells)."""
    if mode != 5 or h == 0.0:
        return h
    lx = gx - cx
    ly = gy - cy
    norm = math.sqrt(lx * lx + ly * ly)
    return h + 1e-3 * (abs(lx * sin_ay - ly * sin_ax) / norm if norm > 0 else 0.0)


@numba.njit(cache=True, inline="always")
def _landmark_term(n_lm: int, lm: npt.NDArray[np.float32], lm_t: npt.NDArray[np.float64], w_t: float, v: int,
                   w_v: float) -> float:
    """The landmarks' bound on the cost from ``v`` to the target (see :mod:`usvmission.grid.landmarks`)."""
    out = 0.0
    for i in range(n_lm):
        f_v = float(lm[i, v])
        a = lm_t[i] - f_v
        b = f_v - lm_t[i] - w_v + w_t
        if b > a:
            a = b
        if a > out:  # NaN (a landmark the target cannot reach) is never taken
            out = a
    return out


@numba.njit(cache=True, nogil=True)
def search_kernel(
    nav: npt.NDArray[np.bool_], ncls: npt.NDArray[np.uint8], wtable: npt.NDArray[np.float64],
    offs: npt.NDArray[np.int64], stepc: npt.NDArray[np.float64], kind: int, x0: float, y0: float, s: float,
    src: int, targets: npt.NDArray[np.int64], mode: int,
    g: npt.NDArray[np.float64], parent: npt.NDArray[np.uint8], stamp: npt.NDArray[np.int32], qid: int,
    lane: npt.NDArray[np.uint8], lane_dirs: npt.NDArray[np.float64], reverse: bool = False,
    depth: npt.NDArray[np.uint16] = np.zeros((0, 1, 1), dtype=np.uint16),
    depth_add: npt.NDArray[np.float64] = np.zeros(0, dtype=np.float64),
    goal_depth: npt.NDArray[np.float64] = np.zeros(0, dtype=np.float64),
    lm: npt.NDArray[np.float32] = np.zeros((0, 1), dtype=np.float32),
    lm_t: npt.NDArray[np.float64] = np.zeros(0, dtype=np.float64), w_t: float = 0.0,
) -> tuple[int, int, int]:
    """
    Best-first search from ``src``; stops when every target is closed (all cells if none).

    ``stamp[v] == 2 qid`` marks v seen (g, parent valid), ``2 qid + 1`` closed; ``parent[v]`` is the
    neighbour index k of the step that reached v (``ROOT`` at the source). A step into or out of
    a traffic-lane cell more than 90 degrees against the lane's direction is not taken (``lane`` of
    shape (1, 1) means no lanes; with ``reverse`` the search runs from the goal back, so each step is judged
    as the boat will sail it, the other way). ``depth`` and ``depth_add`` tighten the hex heuristics inside
    penalised regions (:attr:`~usvmission.grid.costs.EnvironmentModel.penalty_depth`), the landmark fields
    ``lm`` (their values ``lm_t`` at the target, NaN where unusable, and the target's weight ``w_t``) round land
    (:mod:`~usvmission.grid.landmarks`). Returns (traversed, extended, targets reached).
    """
    nrows, ncols = nav.shape
    has_lanes = lane.shape[0] == nrows and lane.shape[1] == ncols
    ntar = targets.size
    gr = targets[0] // ncols if ntar == 1 else 0
    gc = targets[0] % ncols if ntar == 1 else 0
    h_mode = mode if ntar == 1 else 0
    n_depth = depth.shape[0] if (h_mode == 1 or h_mode == 5) and depth.shape[1] == nrows else 0
    n_lm = lm.shape[0] if (h_mode == 1 or h_mode == 5) and lm.shape[1] == nrows * ncols else 0
    sr = src // ncols
    sc = src % ncols
    dxk = col_step(kind, s)
    sx = col_x0(kind, x0, s, sr) + dxk * sc
    sy = row_y(kind, y0, s, sr)
    gx = col_x0(kind, x0, s, gr) + dxk * gc
    gy = row_y(kind, y0, s, gr)
    ax = gx - sx
    ay = gy - sy
    an = math.sqrt(ax * ax + ay * ay)
    if an > 0:
        ax /= an
        ay /= an
    open_tag = 2 * qid
    closed_tag = 2 * qid + 1
    cap = 1024
    hf = np.empty(cap, dtype=np.float64)
    hh = np.empty(cap, dtype=np.float64)
    hn = np.empty(cap, dtype=np.int64)
    g[src] = 0.0
    parent[src] = ROOT
    stamp[src] = open_tag
    h0 = _heuristic(h_mode, sr, sc, gr, gc, ax, ay, sx, sy, gx, gy)
    h0 += _depth_term(n_depth, depth, depth_add, sr, sc, goal_depth, h0)
    h0 = max(h0, _landmark_term(n_lm, lm, lm_t, w_t, src, wtable[ncls[sr, sc]]))
    n = heap.push(hf, hh, hn, 0, h0, _tie(h_mode, h0, ax, ay, sx, sy, gx, gy), src)
    traversed = 1
    extended = 0
    reached = 0
    k_count = offs.shape[1]
    while n > 0:
        u = hn[0]
        n = heap.pop(hf, hh, hn, n)
        if stamp[u] == closed_tag:
            continue
        stamp[u] = closed_tag
        extended += 1
        if ntar > 0:
            for t in range(ntar):
                if targets[t] == u:
                    reached += 1
            if reached == ntar:
                break
        ur = u // ncols
        uc = u % ncols
        par = ur & 1
        gu = g[u]
        ux = col_x0(kind, x0, s, ur) + dxk * uc
        uy = row_y(kind, y0, s, ur)
        for k in range(k_count):
            vr = ur + offs[par, k, 0]
            vc = uc + offs[par, k, 1]
            if vr < 0 or vr >= nrows or vc < 0 or vc >= ncols:
                continue
            if not nav[vr, vc]:
                continue
            v = vr * ncols + vc
            if stamp[v] == closed_tag:
                continue
            vx = col_x0(kind, x0, s, vr) + dxk * vc
            vy = row_y(kind, y0, s, vr)
            if has_lanes and (lane[ur, uc] > 0 or lane[vr, vc] > 0):
                mx, my = (ux - vx, uy - vy) if reverse else (vx - ux, vy - uy)
                if against_lane(lane[ur, uc], lane_dirs, mx, my) or against_lane(lane[vr, vc], lane_dirs, mx, my):
                    continue
            w_v = wtable[ncls[vr, vc]]
            gv = gu + stepc[k] * w_v
            if stamp[v] == open_tag and gv >= g[v]:
                continue
            g[v] = gv
            parent[v] = k
            stamp[v] = open_tag
            hv = _heuristic(h_mode, vr, vc, gr, gc, ax, ay, vx, vy, gx, gy)
            hv += _depth_term(n_depth, depth, depth_add, vr, vc, goal_depth, hv)
            if n_lm:
                hv = max(hv, _landmark_term(n_lm, lm, lm_t, w_t, v, w_v))
            traversed += 1
            hf, hh, hn = heap.grow(hf, hh, hn, n)
            n = heap.push(hf, hh, hn, n, gv + hv, _tie(h_mode, hv, ax, ay, vx, vy, gx, gy), v)
    return traversed, extended, reached


@numba.njit(cache=True, nogil=True)
def _trace(parent: npt.NDArray[np.uint8], node: int, offs: npt.NDArray[np.int64], ncols: int) -> npt.NDArray[np.int64]:
    """Cells from the source to ``node``, following the parent steps back (the row step of k is parity-free)."""
    n = 1
    v = node
    while parent[v] != ROOT:
        k = parent[v]
        ur = v // ncols - offs[0, k, 0]
        v = ur * ncols + v % ncols - offs[ur & 1, k, 1]
        n += 1
    out = np.empty(n, dtype=np.int64)
    v = node
    for i in range(n - 1, -1, -1):
        out[i] = v
        if i:
            k = parent[v]
            ur = v // ncols - offs[0, k, 0]
            v = ur * ncols + v % ncols - offs[ur & 1, k, 1]
    return out


class Workspace:
    """
    Reusable search state for one grid size (one per thread): 13 bytes a cell.

    ``g`` (float64) and ``parent`` (uint8 step index) are allocated but never cleared, ``stamp`` (int32)
    is zero-filled lazily by the operating system; only the pages a search touches become resident, so a
    first query costs what it explores, not the grid.
    """

    BYTES_PER_CELL = 13

    def __init__(self, size: int) -> None:
        self.g = np.empty(size, dtype=np.float64)
        self.parent = np.empty(size, dtype=np.uint8)
        self.stamp = np.zeros(size, dtype=np.int32)
        self.qid = 0

    def next_query(self) -> int:
        """A fresh query id, so that nothing needs clearing between searches."""
        self.qid += 1
        return self.qid


_LOCAL = threading.local()


def _workspace(size: int) -> Workspace:
    ws: Workspace | None = getattr(_LOCAL, "ws", None)
    if ws is None or ws.g.size != size:
        ws = Workspace(size)
        _LOCAL.ws = ws
    return ws


def _neighbour_tables(env: EnvironmentModel, method: Method) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.float64]]:
    is_hex = isinstance(env.grid, HexGrid)
    if method in ("square4", "square8"):
        if is_hex:
            raise ValueError(f"method {method!r} needs a square-grid model (build_model(square=4|8))")
        table = SQUARE4 if method == "square4" else SQUARE8
        offs = np.stack([table, table])
        stepc = np.hypot(table[:, 0], table[:, 1]).astype(np.float64)
        return np.ascontiguousarray(offs), stepc
    if not is_hex:
        raise ValueError(f"method {method!r} needs a hex-grid model")
    return NEIGHBOURS_BY_PARITY, np.ones(6, dtype=np.float64)


def run_search(env: EnvironmentModel, src: int, targets: IntArray, method: Method, ws: Workspace,
               reverse: bool = False) -> tuple[int, int, int]:
    offs, stepc = _neighbour_tables(env, method)
    kind, x0, y0, s, _, _ = grid_params(env.grid)
    depth, add = _NO_DEPTH
    goal_depth = np.zeros(0, dtype=np.float64)
    if _needs_depth(env, src, targets, method):
        assert env.penalty is not None
        flat = env.penalty.reshape(-1)
        depth, add = env.penalty_depth_upto(int(max(flat[src], flat[int(targets[0])])))
        goal_depth = _goal_depth(env, src, int(targets[0]), depth)
    lm, lm_t, w_t = _NO_LANDMARKS
    marks = env.landmarks if method in ("hex", "guided") and targets.size == 1 else None
    if marks is not None:
        t = int(targets[0])
        lm, lm_t, w_t = marks.fields, marks.at_target(t, src), float(env.cost_table[env.cost_class.reshape(-1)[t]])
    return search_kernel(
        env.navigable, env.cost_class, env.cost_table, offs, stepc, kind, x0, y0, s,
        src, targets, _MODES[method], ws.g, ws.parent, ws.stamp, ws.next_query(), env.lanes, env.lane_dirs, reverse,
        depth, add, goal_depth, lm, lm_t, w_t,
    )


_NO_DEPTH = (np.zeros((0, 1, 1), dtype=np.uint16), np.zeros(0, dtype=np.float64))
_NO_LANDMARKS = (np.zeros((0, 1), dtype=np.float32), np.zeros(0, dtype=np.float64), 0.0)


def _goal_depth(env: EnvironmentModel, src: int, target: int, depth: npt.NDArray[np.uint16]) -> npt.NDArray[np.float64]:
    """
    Per level, the target's depth for the bound: its steps through penalised water (``depth``), but never more
    than its hex distance to the nearest navigable cell below the level, which keeps the heuristic consistent
    where land lengthens the way out (no cell outside the level is nearer the target than that). The rings are
    searched out to twice the start's distance only (a smaller value is as consistent, and at the start,
    where it matters most, the bound is whole).
    """
    assert env.penalty is not None
    ncols = env.grid.ncols
    r, c = divmod(target, ncols)
    sr, sc = divmod(src, ncols)
    dx = (sc - (sr + (sr & 1)) // 2) - (c - (r + (r & 1)) // 2)  # eq. (5) and (12)
    reach = 2 * ((abs(dx) + abs(sr - r) + abs(dx + sr - r)) // 2) + 2
    out = np.empty(depth.shape[0], dtype=np.float64)
    for i, k in enumerate(env.penalty_levels[:depth.shape[0]]):
        out[i] = raster.hex_ring_nearest(env.navigable, env.penalty, k, r, c, min(int(depth[i, r, c]), reach))
    return out


def _needs_depth(env: EnvironmentModel, src: int, targets: IntArray, method: Method) -> bool:
    """
    Whether the search takes the penalty-depth bound: a hex search to one target with an end in a penalised
    cell, where the plain distance bound is far too low. Elsewhere the plain bound (also admissible) spares
    computing the depth field (0.5 s at 1e7 cells) on a query that gains little from it.
    """
    if method not in ("hex", "guided") or targets.size != 1 or env.penalty is None:
        return False
    flat = env.penalty.reshape(-1)
    return bool(flat[src] > 0 or flat[int(targets[0])] > 0)


def search_backwards(env: EnvironmentModel, start: tuple[int, int], goal: tuple[int, int], method: Method) -> bool:
    """
    Whether to search from the goal back to the start: when the goal lies deeper in penalised areas.

    A* pays for expensive cells where it meets them; met near its end (a goal inside an avoided area)
    they make it expand nearly every cell that is cheaper to reach, met at its beginning they do not. The
    path found is the same: the two directions' costs differ by ``w(goal) - w(start)`` on every path.
    """
    if method != "guided" or env.penalty is None:
        return False
    return bool(env.penalty[goal] > env.penalty[start])


def astar(
    env: EnvironmentModel,
    start: tuple[int, int],
    goal: tuple[int, int],
    method: Method = "guided",
    names: tuple[str, str] = ("start", "goal"),
) -> GridPath:
    """
    Cheapest path of cells from ``start`` to ``goal`` (``(row, col)`` each).

    Raises
    ------
    NoPathError
        If no navigable path joins them (for example a closed basin).
    """
    ncols = env.grid.ncols
    for (r, c), name in zip((start, goal), names):
        if not env.grid.contains(r, c) or not env.navigable[r, c]:
            raise NoPathError(names[0], names[1], f"{name} cell ({r}, {c}) is not navigable")
    ws = _workspace(env.grid.size)
    src = start[0] * ncols + start[1]
    dst = goal[0] * ncols + goal[1]
    backwards = search_backwards(env, start, goal, method)
    t0 = time.perf_counter()
    if backwards:
        traversed, extended, reached = run_search(env, dst, np.array([src], dtype=np.int64), method, ws, reverse=True)
    else:
        traversed, extended, reached = run_search(env, src, np.array([dst], dtype=np.int64), method, ws)
    elapsed = time.perf_counter() - t0
    if not reached:
        inner, outer = (names[1], names[0]) if backwards else (names[0], names[1])
        raise NoPathError(names[0], names[1], f"no navigable path: the water reachable from {inner} ({extended} of the "
                                              f"grid's {env.grid.size} cells) does not reach {outer}, so {inner} is "
                                              "enclosed at this clearance (a closed basin, or passages narrower than "
                                              "the clearance and the cells allow)")
    offs, _ = _neighbour_tables(env, method)
    if backwards:
        nodes = _trace(ws.parent, src, offs, ncols)[::-1].copy()
        cost = float(ws.g[src]) - env.weight_at(*start) + env.weight_at(*goal)
    else:
        nodes = _trace(ws.parent, dst, offs, ncols)
        cost = float(ws.g[dst])
    return GridPath(nodes // ncols, nodes % ncols, cost, traversed, extended, elapsed)


def lanes_matter(env: EnvironmentModel, path: GridPath) -> bool:
    """
    Whether the way back could differ from ``path`` reversed because of traffic lanes.

    Not when the path touches no lane cell and no lane cell lies inside the ellipse of cells ``v`` with
    ``D(goal, v) + D(v, start)`` at most the reversed path's cost: every step costs at least 1, so any
    cheaper way back lies inside it, and one with no lane cell would, reversed, have beaten ``path``.
    """
    if not env.directional or not isinstance(env.grid, HexGrid):
        return env.directional
    lane = env.lanes
    if (lane[path.rows, path.cols] > 0).any():
        return True
    rows, cols = env.lane_cells
    s = (int(path.rows[0]), int(path.cols[0]))
    g = (int(path.rows[-1]), int(path.cols[-1]))
    bound = path.cost - env.weight_at(*g) + env.weight_at(*s)
    d = offset_distance(s[0], s[1], rows, cols) + offset_distance(g[0], g[1], rows, cols)
    return bool((d <= bound + 1e-9).any())


def one_to_many(
    env: EnvironmentModel, source: tuple[int, int], targets: list[tuple[int, int]]
) -> list[GridPath | None]:
    """
    Dijkstra from one cell until every target is settled; a path per target (None if unreachable).

    Cheaper than one A* per pair once there are many targets.
    """
    ncols = env.grid.ncols
    ws = _workspace(env.grid.size)
    src = source[0] * ncols + source[1]
    tar = np.array([r * ncols + c for r, c in targets], dtype=np.int64)
    t0 = time.perf_counter()
    qid_before = ws.qid
    traversed, extended, _ = run_search(env, src, tar, "dijkstra", ws)
    offs, _ = _neighbour_tables(env, "dijkstra")
    elapsed = time.perf_counter() - t0
    closed = 2 * (qid_before + 1) + 1
    out: list[GridPath | None] = []
    for t in tar:
        if ws.stamp[t] != closed:
            out.append(None)
            continue
        nodes = _trace(ws.parent, int(t), offs, ncols)
        out.append(GridPath(nodes // ncols, nodes % ncols, float(ws.g[t]), traversed, extended, elapsed))
    return out
