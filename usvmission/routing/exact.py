"""
The chart's exact geometry as a planner: points, straight legs and a corridor search that no grid blocks.

The hex grid is the paper's model and plans most of every route; it can only be as fine as its cells. Three
things here answer from the navigable polygons themselves, in the model's metric plane:

* :meth:`ExactWater.point_clearance_m` and :meth:`ExactWater.leg_ok`: whether a point or a straight leg keeps a
  clearance from every unsafe boundary (land, the safety contour, dangers, structures, closed areas) and the
  buoy clearance from floating marks, to within :data:`TOLERANCE_M`;
* :func:`corridor_path`: the shortest path through a constrained Delaunay triangulation of the connected part
  of the navigable water holding both points, pulled taut (the funnel algorithm); it exists whenever the water
  connects them, whatever the hex side;
* :func:`narrowest_passage`: where the water, clearance aside, joins two points that the clearance
  separates, and how wide that passage is.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field, replace

import numba
import numpy as np
import numpy.typing as npt
import shapely
import shapely.ops

from usvmission.charts.navigable import NavigableArea, clear_buffer
from usvmission.once import instance_lock, once

FloatArray = npt.NDArray[np.float64]
#: Legs and points may come this much nearer than a clearance (floating point), as in ``check``.
TOLERANCE_M = 0.05


#: How far (m) a corridor kept out of an area or a lane stays outside its edge.
KEEP_OUT_M = 1.0


@dataclass(frozen=True)
class ExactWater:
    """
    Exact clearance tests on a navigable area in a metric plane.

    Attributes
    ----------
    area
        The navigable area (its ``water`` is eroded by the clearance; ``free`` below is not).
    clearance_m, buoy_clearance_m
        What is kept from every unsafe boundary, and from floating marks.
    """

    area: NavigableArea
    clearance_m: float
    buoy_clearance_m: float
    _triangles: dict[int, tuple[shapely.STRtree, FloatArray, npt.NDArray[np.int64]]] = field(
        default_factory=dict, repr=False, compare=False)
    _variants: dict[str, ExactWater] = field(default_factory=dict, repr=False, compare=False)

    @once
    def penalised(self) -> dict[int, tuple[shapely.Geometry, shapely.Geometry]]:
        """
        Per penalty level present (1 caution, 2 avoid, as the grid's), the areas at that level or above twice:
        grown by :data:`KEEP_OUT_M` (what a corridor kept out of them stays out of, since a way round runs along
        the edge) and shrunk by 0.5 m (their inside, where each metre costs the level's factor).
        """
        level = {"caution": 1, "avoid": 2}
        found = [(level[f.action], f.geometry) for f in self.area.areas if f.action in level]
        out = {}
        for lv in sorted({k for k, _ in found}):
            union = shapely.union_all([geom for k, geom in found if k >= lv])
            out[lv] = (shapely.buffer(union, KEEP_OUT_M, quad_segs=2), shapely.buffer(union, -0.5))
        return out

    def without(self, key: str, geometry: shapely.Geometry) -> ExactWater:
        """The same water with ``geometry`` taken out of the navigable polygon (the unsafe boundary and the
        clearance tests are the same), made once per ``key``: a corridor that keeps out of avoided areas."""
        with instance_lock(self):
            if key not in self._variants:
                water = shapely.difference(self.area.water, geometry)
                self._variants[key] = ExactWater(replace(self.area, water=water), self.clearance_m,
                                                 self.buoy_clearance_m)
            return self._variants[key]

    @once
    def free(self) -> shapely.Geometry:
        """Deep water inside the coverage, less land, dangers, structures and closed areas (no clearance)."""
        free = self.area.free
        shapely.prepare(free)
        return free

    @once
    def edges(self) -> shapely.Geometry:
        """The unsafe boundary: the boundary of :attr:`free`."""
        edge = shapely.boundary(self.free)
        shapely.prepare(edge)
        return edge

    @once
    def marks(self) -> shapely.Geometry:
        """The floating marks, kept clear by the buoy clearance."""
        m = shapely.union_all([f.geometry for f in self.area.features if f.rule == "floating mark"])
        shapely.prepare(m)
        return m

    @once
    def parts(self) -> npt.NDArray[np.object_]:
        """The connected parts of the navigable water (at the clearance)."""
        parts: npt.NDArray[np.object_] = shapely.get_parts(self.area.water)
        shapely.prepare(parts)
        return parts

    def point_clearance_m(self, xy: FloatArray) -> float:
        """Metres from a point to the nearest unsafe boundary (0 if outside the free water)."""
        p = shapely.Point(float(xy[0]), float(xy[1]))
        if not shapely.covers(self.free, p):
            return 0.0
        return float(shapely.distance(self.edges, p))

    def point_ok(self, xy: FloatArray, clearance_m: float | None = None) -> bool:
        """Whether a point keeps the clearance (or ``clearance_m``) and the buoy clearance."""
        c = self.clearance_m if clearance_m is None else clearance_m
        p = shapely.Point(float(xy[0]), float(xy[1]))
        return bool(shapely.covers(self.free, p) and not shapely.dwithin(self.edges, p, c - TOLERANCE_M)
                    and not shapely.dwithin(self.marks, p, self.buoy_clearance_m - TOLERANCE_M))

    def leg_ok(self, p: FloatArray, q: FloatArray, clearance_m: float | None = None) -> bool:
        """Whether the straight leg ``p -> q`` keeps the clearance (or ``clearance_m``) all along."""
        c = self.clearance_m if clearance_m is None else clearance_m
        leg = shapely.LineString([(float(p[0]), float(p[1])), (float(q[0]), float(q[1]))])
        return bool(shapely.covers(self.free, leg) and not shapely.dwithin(self.edges, leg, c - TOLERANCE_M)
                    and not shapely.dwithin(self.marks, leg, self.buoy_clearance_m - TOLERANCE_M))

    def part_of(self, xy: FloatArray) -> int:
        """Index of the connected part of the navigable water holding a point (-1 if none does)."""
        hits = np.nonzero(shapely.covers(self.parts, shapely.Point(float(xy[0]), float(xy[1]))))[0]
        return int(hits[0]) if hits.size else -1

    def triangulation(self, k: int) -> tuple[shapely.STRtree, FloatArray, npt.NDArray[np.int64]]:
        """Triangles of water part ``k`` (made once): ``(a tree over them, (n, 3, 2) corners, (n, 3) neighbour
        across each edge or -1)``."""
        with instance_lock(self):
            if k not in self._triangles:
                tris = shapely.get_parts(shapely.constrained_delaunay_triangles(self.parts[k]))
                corners = shapely.get_coordinates(shapely.get_exterior_ring(tris)).reshape(-1, 4, 2)[:, :3]
                self._triangles[k] = (shapely.STRtree(tris), corners, _neighbours(corners))
            return self._triangles[k]


def _neighbours(corners: FloatArray) -> npt.NDArray[np.int64]:
    """For each triangle and each edge k (corner k to k+1), the triangle across it, or -1 on the boundary."""
    n = len(corners)
    flat = corners.reshape(-1, 2)
    _, vid = np.unique(np.round(flat, 6), axis=0, return_inverse=True)
    vid = vid.reshape(n, 3)
    a = vid
    b = np.roll(vid, -1, axis=1)
    lo, hi = np.minimum(a, b).ravel(), np.maximum(a, b).ravel()
    key = lo.astype(np.int64) * (int(vid.max()) + 1) + hi
    order = np.argsort(key, kind="stable")
    ks = key[order]
    out = np.full(3 * n, -1, dtype=np.int64)
    same = np.nonzero(ks[1:] == ks[:-1])[0]
    first, second = order[same], order[same + 1]
    out[first] = second // 3
    out[second] = first // 3
    return out.reshape(n, 3)


Pt = tuple[float, float]


def _cross(o: Pt, a: Pt, b: Pt) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def funnel(start: FloatArray, goal: FloatArray, portals: list[tuple[Pt, Pt]]) -> FloatArray:
    """
    The taut path through a sequence of portals ``(left, right)`` as seen travelling, start to goal.

    The "simple stupid funnel" of Mononen (Recast's string pulling), with ``x`` east and ``y`` north; on plain
    floats (on numpy points it spent 12 minutes on the 17,000 channels of one harbour survey's line ends).
    """
    s: Pt = (float(start[0]), float(start[1]))
    g: Pt = (float(goal[0]), float(goal[1]))
    pts: list[tuple[Pt, Pt]] = [(s, s), *portals, (g, g)]
    path = [s]
    apex = left = right = s
    apex_i = left_i = right_i = 0
    i = 1
    while i < len(pts):
        pl, pr = pts[i]
        if _cross(apex, right, pr) >= 0.0:  # the new right is not outside the funnel's right side
            if apex == right or _cross(apex, left, pr) < 0.0:
                right, right_i = pr, i
            else:  # it crosses over the left side: the left corner is a waypoint
                path.append(left)
                apex, apex_i = left, left_i
                left = right = apex
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        if _cross(apex, left, pl) <= 0.0:  # the new left is not outside the funnel's left side
            if apex == left or _cross(apex, right, pl) > 0.0:
                left, left_i = pl, i
            else:
                path.append(right)
                apex, apex_i = right, right_i
                left = right = apex
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        i += 1
    if len(path) == 1 or path[-1] != g:
        path.append(g)
    return np.array(path, dtype=np.float64)


@numba.njit(cache=True)
def funnel_length_kernel(pts: FloatArray) -> float:
    """
    The length of :func:`funnel`'s taut path through ``pts`` ((m, 2, 2): left and right of each portal, the start
    and the goal as portals of one point), compiled: a harbour survey's line ends need 17,000 channels pulled taut.
    """
    n = pts.shape[0]
    ax, ay = pts[0, 0, 0], pts[0, 0, 1]
    lx, ly, rx, ry = ax, ay, ax, ay
    apex_i = left_i = right_i = 0
    total = 0.0
    i = 1
    while i < n:
        plx, ply, prx, pry = pts[i, 0, 0], pts[i, 0, 1], pts[i, 1, 0], pts[i, 1, 1]
        if (rx - ax) * (pry - ay) - (ry - ay) * (prx - ax) >= 0.0:
            if (ax == rx and ay == ry) or (lx - ax) * (pry - ay) - (ly - ay) * (prx - ax) < 0.0:
                rx, ry, right_i = prx, pry, i
            else:
                total += math.hypot(lx - ax, ly - ay)
                ax, ay, apex_i = lx, ly, left_i
                lx, ly, rx, ry = ax, ay, ax, ay
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        if (lx - ax) * (ply - ay) - (ly - ay) * (plx - ax) <= 0.0:
            if (ax == lx and ay == ly) or (rx - ax) * (ply - ay) - (ry - ay) * (plx - ax) > 0.0:
                lx, ly, left_i = plx, ply, i
            else:
                total += math.hypot(rx - ax, ry - ay)
                ax, ay, apex_i = rx, ry, right_i
                lx, ly, rx, ry = ax, ay, ax, ay
                left_i = right_i = apex_i
                i = apex_i + 1
                continue
        i += 1
    return total + math.hypot(pts[n - 1, 0, 0] - ax, pts[n - 1, 0, 1] - ay)


def corridor_path(water: ExactWater, start: FloatArray, goal: FloatArray) -> FloatArray | None:
    """
    The shortest way from ``start`` to ``goal`` through the navigable water's triangulation, pulled taut.

    None if the two points do not lie in one connected part of the water (at the clearance).
    """
    start, goal = np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64)
    s_in, g_in = _into_water(water, start), _into_water(water, goal)
    if s_in is None or g_in is None:
        return None
    part = water.part_of(s_in)
    if part < 0 or water.part_of(g_in) != part:
        return None
    core = _through(water, part, s_in, g_in)
    if core is None:
        return None
    head = [start] if not np.array_equal(s_in, start) else []
    tail = [goal] if not np.array_equal(g_in, goal) else []
    return np.array([*head, *core, *tail])


def corridor_lengths(water: ExactWater, start: FloatArray, goals: FloatArray) -> FloatArray:
    """
    The lengths of the taut way through the water from ``start`` to each of ``goals`` (``inf`` where there is
    none), with one search over the triangles for all of them: the channels of a Dijkstra from the start's
    triangle (edge midpoint to edge midpoint, as :func:`corridor_path`'s A*), each pulled taut by the funnel.
    """
    start = np.asarray(start, dtype=np.float64)
    out = np.full(len(goals), np.inf)
    s_in = _into_water(water, start)
    if s_in is None:
        return out
    part = water.part_of(s_in)
    tree, corners, nbr = water.triangulation(part)
    s_tri = _triangle_at(tree, s_in)
    if s_tri < 0:
        return out
    want: dict[int, list[tuple[int, FloatArray, FloatArray]]] = {}
    for k, goal in enumerate(np.asarray(goals, dtype=np.float64)):
        g_in = _into_water(water, goal)
        if g_in is None or water.part_of(g_in) != part:
            continue
        g_tri = _triangle_at(tree, g_in)
        if g_tri >= 0:
            want.setdefault(g_tri, []).append((k, g_in, goal))
    mids = (corners + np.roll(corners, -1, axis=1)) / 2
    came: dict[tuple[int, int], tuple[int, int] | None] = {}
    arrive: dict[int, tuple[int, int] | None] = {s_tri: None}  # goal triangle -> the state that entered it
    best: dict[tuple[int, int], float] = {}
    heap: list[tuple[float, int, int]] = []
    for k in range(3):
        if nbr[s_tri, k] >= 0:
            m = mids[s_tri, k]
            best[(s_tri, k)] = math.hypot(m[0] - s_in[0], m[1] - s_in[1])
            came[(s_tri, k)] = None
            heapq.heappush(heap, (best[(s_tri, k)], s_tri, k))
    left = set(want) - {s_tri}
    while heap and left:
        d, t, k = heapq.heappop(heap)
        if d > best.get((t, k), math.inf) + 1e-9:
            continue
        u = int(nbr[t, k])
        if u in left:
            arrive[u] = (t, k)
            left.discard(u)
        m = mids[t, k]
        for j in range(3):
            v = int(nbr[u, j])
            if v < 0 or v == t:
                continue
            nd = d + math.hypot(mids[u, j][0] - m[0], mids[u, j][1] - m[1])
            if nd < best.get((u, j), math.inf) - 1e-9:
                best[(u, j)], came[(u, j)] = nd, (t, k)
                heapq.heappush(heap, (nd, u, j))
    for g_tri, targets in want.items():
        if g_tri not in arrive:
            continue
        chain = [g_tri]
        node = arrive[g_tri]
        while node is not None:
            chain.append(node[0])
            node = came[node]
        chain.reverse()
        middle = np.array(_portals(corners, nbr, chain), dtype=np.float64).reshape(-1, 2, 2)
        for k, g_in, goal in targets:
            ends = float(np.hypot(*(s_in - start))) + float(np.hypot(*(goal - g_in)))
            pts = np.concatenate([np.stack([s_in, s_in])[None], middle, np.stack([g_in, g_in])[None]])
            out[k] = funnel_length_kernel(pts) + ends
    return out


def _portals(corners: FloatArray, nbr: npt.NDArray[np.int64], chain: list[int]) -> list[tuple[Pt, Pt]]:
    """The shared edges along a chain of triangles, each as (left, right) seen travelling."""
    portals: list[tuple[Pt, Pt]] = []
    for t, u in zip(chain[:-1], chain[1:]):
        tri = corners[t].tolist()
        across = nbr[t].tolist()
        k = across.index(u)
        a, b = (tri[k][0], tri[k][1]), (tri[(k + 1) % 3][0], tri[(k + 1) % 3][1])
        c = ((tri[0][0] + tri[1][0] + tri[2][0]) / 3, (tri[0][1] + tri[1][1] + tri[2][1]) / 3)
        # the triangle's corners run one way round; seen from inside it, edge a -> b has a on one side
        if _cross(c, a, b) > 0:  # counter-clockwise: a is on the right going out
            portals.append((b, a))
        else:
            portals.append((a, b))
    return portals


def _into_water(water: ExactWater, xy: FloatArray) -> FloatArray | None:
    """The point, or the nearest point of the navigable polygon when the point keeps the clearance just outside it."""
    if water.part_of(xy) >= 0:
        return xy
    p = shapely.Point(float(xy[0]), float(xy[1]))
    if shapely.distance(water.area.water, p) > 1.0:  # the polygon errs inward by at most 0.3 m at 20 m (clear_buffer)
        return None
    _, q = shapely.ops.nearest_points(p, water.area.water)
    qx, qy = shapely.get_coordinates(q)[0]
    inner = np.array([qx, qy]) + (np.array([qx, qy]) - xy) / max(float(np.hypot(*(np.array([qx, qy]) - xy))), 1e-9) * 0.01
    return inner if water.part_of(inner) >= 0 and water.leg_ok(xy, inner) else None


def _through(water: ExactWater, part: int, start: FloatArray, goal: FloatArray) -> FloatArray | None:
    tree, corners, nbr = water.triangulation(part)
    s_tri = _triangle_at(tree, start)
    g_tri = _triangle_at(tree, goal)
    if s_tri < 0 or g_tri < 0:
        return None
    seq = _triangle_chain(corners, nbr, s_tri, g_tri, start, goal)
    if seq is None:
        return None
    portals = _portals(corners, nbr, seq)
    return funnel(np.asarray(start, dtype=np.float64), np.asarray(goal, dtype=np.float64), portals)


def _triangle_at(tree: shapely.STRtree, xy: FloatArray) -> int:
    p = shapely.Point(float(xy[0]), float(xy[1]))
    hits = tree.query(p, predicate="intersects")
    return int(hits[0]) if hits.size else -1


def _triangle_chain(corners: FloatArray, nbr: npt.NDArray[np.int64], s: int, g: int, start: FloatArray,
                    goal: FloatArray) -> list[int] | None:
    """A* over triangles, moving between edge midpoints (the channel the funnel then pulls taut)."""
    if s == g:
        return [s]
    mids = (corners + np.roll(corners, -1, axis=1)) / 2  # (n, 3, 2): midpoint of edge k
    best: dict[tuple[int, int], float] = {}
    came: dict[tuple[int, int], tuple[int, int] | None] = {}
    heap: list[tuple[float, float, int, int]] = []
    gx, gy = float(goal[0]), float(goal[1])
    for k in range(3):
        u = int(nbr[s, k])
        if u < 0:
            continue
        m = mids[s, k]
        d = math.hypot(m[0] - start[0], m[1] - start[1])
        best[(s, k)] = d
        came[(s, k)] = None
        heapq.heappush(heap, (d + math.hypot(m[0] - gx, m[1] - gy), d, s, k))
    while heap:
        _, d, t, k = heapq.heappop(heap)
        if d > best.get((t, k), math.inf) + 1e-9:
            continue
        u = int(nbr[t, k])
        m = mids[t, k]
        if u == g:
            chain = [g]
            node: tuple[int, int] | None = (t, k)
            while node is not None:
                chain.append(node[0])
                node = came[node]
            return chain[::-1]
        for j in range(3):
            v = int(nbr[u, j])
            if v < 0 or v == t:
                continue
            n2 = mids[u, j]
            nd = d + math.hypot(n2[0] - m[0], n2[1] - m[1])
            if nd < best.get((u, j), math.inf) - 1e-9:
                best[(u, j)] = nd
                came[(u, j)] = (t, k)
                heapq.heappush(heap, (nd + math.hypot(n2[0] - gx, n2[1] - gy), nd, u, j))
    return None


@dataclass(frozen=True)
class Passage:
    """A narrow passage: where it is (plane x, y) and how wide the water is there, clearance aside."""

    x: float
    y: float
    width_m: float


def narrowest_passage(water: ExactWater, start: FloatArray, goal: FloatArray, steps: int = 7) -> Passage | None:
    """
    Where the free water joins two points that the clearance separates, and its width there.

    None if even the free water (no clearance) does not join them. The largest clearance that still joins
    them is found by halving (``steps`` rounds); the passage is the narrowest place on the corridor path at
    that clearance, and its width twice that place's distance to the unsafe boundary.
    """
    free = water.free

    def joined(c: float) -> shapely.Geometry | None:
        eroded = clear_buffer(free, -c) if c > 0 else free
        for part in shapely.get_parts(eroded):
            if shapely.covers(part, shapely.Point(*start)) and shapely.covers(part, shapely.Point(*goal)):
                return part
        return None

    if joined(0.0) is None:
        return None
    lo, hi = 0.0, water.clearance_m
    for _ in range(steps):
        mid = (lo + hi) / 2
        if joined(mid) is not None:
            lo = mid
        else:
            hi = mid
    part = joined(lo)
    if part is None:
        return None
    sub = ExactWater(replace(water.area, water=part), lo, water.buoy_clearance_m)
    path = corridor_path(sub, start, goal)
    if path is None:
        return None
    probes = shapely.points(shapely.get_coordinates(shapely.segmentize(shapely.LineString(path), 2.0)))
    d = shapely.distance(water.edges, probes)
    k = int(np.argmin(d))
    x, y = shapely.get_coordinates(probes[k])[0]
    return Passage(float(x), float(y), 2.0 * float(d[k]))
