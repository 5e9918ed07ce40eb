"""
Landmark cost fields: the search's bound round land (ALT: A*, landmarks and the triangle inequality).

For a landmark ``L`` and its field ``F(v) = d(L, v)``, the cheapest sailing cost from ``L`` to each cell (a step
costs the weight of the cell entered, eq. 13), the triangle inequality bounds the cost from any cell ``v`` to a
target ``t`` from below twice:

* ``d(v, t) >= F(t) - F(v)``, as ``d(L, t) <= d(L, v) + d(v, t)``;
* ``d(v, t) >= F(v) - w(v) - F(t) + w(t)``, as the way back along a path costs the same but for its ends'
  weights: ``d(v, L) = F(v) - w(v) + w(L)``.

Both are consistent (a step changes them by at most its cost), so their maximum over landmarks, and with the
hex distance, keeps A* optimal without reopening cells. Unlike the distance, the bound sees the land between
two points: the search expands little more than the path where a landmark lies behind the target.

The fields ignore traffic lanes (a lane only removes steps, so the bound stays below the cost). They are kept as
float32, and only where that is exact: every weight a multiple of 1/4 (eq. 2's ``1 + n^2 / 4`` times whole area
factors, as by default) and every field value below 2^22. With other factors there are no landmarks (the
search keeps its other bounds) rather than a bound rounded the wrong way.

Landmarks are placed by the farthest-point rule on the largest connected water: the first the farthest cell from
a seed, each next the cell farthest from all those placed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from usvmission.grid.hexgrid import NEIGHBOURS_BY_PARITY

#: Landmarks a large hex grid gets, at 4 bytes a cell each.
LANDMARKS = 8
#: Grids of at least this many cells get landmarks (below it a search is fast without them).
MIN_CELLS = 2_000_000
#: ... and of at most this many (above it, 32 B a cell more memory than the search saves in time).
MAX_CELLS = 20_000_000
#: Seeds tried to find the largest connected water.
SEED_TRIES = 4

FloatArray = npt.NDArray[np.float64]
#: A cost field's value (in quarters) where it does not reach: above any field value that is exact in float32.
UNREACHED = 2**31 - 1


@dataclass(frozen=True)
class Landmarks:
    """
    Landmark cells and their cost fields.

    Attributes
    ----------
    cells
        ``(L,)`` flat cell indices of the landmarks.
    fields
        ``(L, nrows * ncols)`` float32: the sailing cost from each landmark to each cell, ``inf`` where the
        landmark's water does not reach.
    """

    cells: npt.NDArray[np.int64]
    fields: npt.NDArray[np.float32]

    def at_target(self, target: int, source: int) -> FloatArray:
        """Each field's value at ``target``, NaN for a landmark that cannot reach both ``target`` and ``source``
        (the kernel then skips it)."""
        out = self.fields[:, target].astype(np.float64)
        out[~(np.isfinite(out) & np.isfinite(self.fields[:, source]))] = np.nan
        return out


@numba.njit(cache=True, nogil=True)
def cost_field_kernel(nav: npt.NDArray[np.bool_], ncls: npt.NDArray[np.uint8], step_q: npt.NDArray[np.int64],
                      offs: npt.NDArray[np.int64], src: int, out: npt.NDArray[np.int32]) -> int:
    """
    Dijkstra from flat cell ``src`` over the whole water, with a bucket queue (Dial's): step costs are whole
    quarters (``step_q``, per cost class), so the open cells sit in a ring of buckets one quarter apart, each a
    linked list, and every push and pop is O(1). ``out`` (a huge value on entry) gets the cost of reaching each
    cell in quarters. Returns the number of cells reached (-1 if a cost passes int32).
    """
    nrows, ncols = nav.shape
    nb = int(step_q.max()) + 1
    head = np.full(nb, -1, dtype=np.int64)
    node = np.empty(1024, dtype=np.int64)
    nxt = np.empty(1024, dtype=np.int64)
    free = -1
    used = 1
    node[0] = src
    nxt[0] = -1
    head[0] = 0
    out[src] = 0
    queued = 1
    cur = 0
    reached = 0
    while queued > 0:
        b = cur % nb
        e = head[b]
        if e < 0:
            cur += 1
            continue
        head[b] = nxt[e]
        queued -= 1
        u = node[e]
        nxt[e] = free
        free = e
        if out[u] != cur:  # a stale entry: u was reached more cheaply since
            continue
        reached += 1
        ur = u // ncols
        uc = u % ncols
        par = ur & 1
        for k in range(offs.shape[1]):
            vr = ur + offs[par, k, 0]
            vc = uc + offs[par, k, 1]
            if vr < 0 or vr >= nrows or vc < 0 or vc >= ncols or not nav[vr, vc]:
                continue
            v = vr * ncols + vc
            dv = cur + step_q[ncls[vr, vc]]
            if dv >= UNREACHED:
                return -1  # beyond int32: far above any field exact in float32
            if dv < out[v]:
                out[v] = dv
                if free >= 0:
                    e = free
                    free = nxt[e]
                else:
                    if used == node.size:
                        node2 = np.empty(2 * used, dtype=np.int64)
                        nxt2 = np.empty(2 * used, dtype=np.int64)
                        node2[:used] = node
                        nxt2[:used] = nxt
                        node, nxt = node2, nxt2
                    e = used
                    used += 1
                node[e] = v
                nxt[e] = head[dv % nb]
                head[dv % nb] = e
                queued += 1
    return reached




def default_count(cells: int) -> int:
    """How many landmarks a hex grid of ``cells`` cells gets by default: :data:`LANDMARKS` from :data:`MIN_CELLS` to
    :data:`MAX_CELLS`, else none."""
    return LANDMARKS if MIN_CELLS <= cells <= MAX_CELLS else 0


def cost_field(navigable: npt.NDArray[np.bool_], cost_class: npt.NDArray[np.uint8], cost_table: FloatArray,
               src: int, out: npt.NDArray[np.float32] | None = None
               ) -> tuple[npt.NDArray[np.float32], int, float]:
    """
    The cost field from flat cell ``src`` into ``out`` (float32, ``inf`` unreached; a new array if None), the
    number of cells it reaches and its largest value (the weights must be whole quarters:
    :func:`exact_in_float32`; the values are exact below 2^22).
    """
    step_q = np.round(np.where(np.isfinite(cost_table), cost_table, 0.0) * 4.0).astype(np.int64)
    out_q = np.full(navigable.size, UNREACHED, dtype=np.int32)
    reached = cost_field_kernel(navigable, cost_class, step_q, NEIGHBOURS_BY_PARITY, src, out_q)
    unreached = out_q == UNREACHED
    top = float(np.max(out_q, where=~unreached, initial=0)) * 0.25 if reached >= 0 else np.inf
    if out is None:
        out = np.empty(navigable.size, dtype=np.float32)
    np.multiply(out_q, np.float32(0.25), out=out, casting="unsafe")
    out[unreached] = np.inf
    return out, reached, top


def exact_in_float32(cost_table: FloatArray) -> bool:
    """Whether every weight is a multiple of 1/4, so that fields below 2^22 are exact in float32."""
    q = cost_table[np.isfinite(cost_table)] * 4.0
    return bool(np.all(q == np.round(q)))


def place_landmarks(navigable: npt.NDArray[np.bool_], cost_class: npt.NDArray[np.uint8], cost_table: FloatArray,
                    count: int) -> Landmarks | None:
    """
    ``count`` landmarks by the farthest-point rule on the largest connected water, or None when the fields
    would not be exact in float32 (or there is no water).
    """
    if count <= 0 or not exact_in_float32(cost_table):
        return None
    flat = navigable.reshape(-1)
    water = int(flat.sum())
    if water == 0:
        return None
    candidates = np.flatnonzero(flat)
    seed_field, best = None, -1
    seen = np.zeros(flat.size, dtype=bool)
    for _ in range(SEED_TRIES):  # the largest water: seeds in water not yet reached, until one holds most of it
        left = candidates[~seen[candidates]]
        if not left.size:
            break
        f, reached, _ = cost_field(navigable, cost_class, cost_table, int(left[left.size // 2]))
        seen |= np.isfinite(f)
        if reached > best:
            seed_field, best = f, reached
        if 2 * best >= water:
            break
    assert seed_field is not None
    del seen, candidates
    nearest = seed_field  # float32, in place: the cost to the nearest landmark so far (-1 off the largest water)
    nearest[~np.isfinite(nearest)] = -1.0
    cells, fields = [], np.empty((count, flat.size), dtype=np.float32)
    for i in range(count):
        cell = int(np.argmax(nearest))
        _, _, top = cost_field(navigable, cost_class, cost_table, cell, fields[i])
        if top >= 2.0 ** 22:
            return None
        cells.append(cell)
        if i:
            np.minimum(nearest, fields[i], out=nearest)
        else:
            np.copyto(nearest, fields[i])
            nearest[~np.isfinite(nearest)] = -1.0
    return Landmarks(np.array(cells, dtype=np.int64), fields)


def warm() -> None:
    """Compile :func:`cost_field_kernel` into numba's cache on a 2 x 2 grid (``make`` does it at install, so the first
    large model does not wait for it)."""
    cost_field(np.ones((2, 2), dtype=bool), np.zeros((2, 2), dtype=np.uint8), np.ones(9), 0)
