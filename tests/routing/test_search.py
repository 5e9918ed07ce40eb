"""The improved A* and its baselines: admissibility, validity, counters, errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.maps import random_env, random_navigable_cells
from usvmission.errors import NoPathError
from usvmission.grid.costs import WEIGHT_TABLE
from usvmission.grid.hexgrid import offset_distance
from usvmission.routing.search import _needs_depth, astar, one_to_many


def path_cost(env, path, diagonal: bool = False) -> float:  # type: ignore[no-untyped-def]
    """Eq. (16) recomputed from the cells: sum of step length times weight of the cell entered."""
    total = 0.0
    for k in range(1, len(path)):
        step = 1.0
        if diagonal and path.rows[k] != path.rows[k - 1] and path.cols[k] != path.cols[k - 1]:
            step = np.sqrt(2.0)
        total += step * WEIGHT_TABLE[env.blocked_neighbours[path.rows[k], path.cols[k]]]
    return total


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 10_000))
def test_improved_astar_is_as_cheap_as_dijkstra(map_seed: int, pair_seed: int) -> None:
    """Eq. (18): the guidance heuristic is admissible, so the cost equals Dijkstra's (h = 0)."""
    _, env = random_env(map_seed)
    a, b = random_navigable_cells(env, pair_seed)
    try:
        ref = astar(env, a, b, "dijkstra")
    except NoPathError:
        with pytest.raises(NoPathError):
            astar(env, a, b, "improved")
        return
    for method in ("guided", "improved", "hex"):
        got = astar(env, a, b, method)  # type: ignore[arg-type]
        assert got.cost == pytest.approx(ref.cost, rel=1e-12)
        assert (got.rows[0], got.cols[0]) == a and (got.rows[-1], got.cols[-1]) == b
        assert env.navigable[got.rows, got.cols].all()
        steps = offset_distance(got.rows[:-1], got.cols[:-1], got.rows[1:], got.cols[1:])
        assert (steps == 1).all()
        assert path_cost(env, got) == pytest.approx(got.cost)
        assert got.traversed >= got.extended > 0


def square_dijkstra(env, conn: int, a, b) -> float:  # type: ignore[no-untyped-def]
    """Independent reference: scipy's Dijkstra on the explicit square graph (step * w of the cell entered)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    from usvmission.grid.costs import SQUARE4, SQUARE8

    nrows, ncols = env.grid.shape
    us, vs, ws = [], [], []
    for r, c in np.argwhere(env.navigable):
        for dr, dc in (SQUARE8 if conn == 8 else SQUARE4):
            r2, c2 = r + dr, c + dc
            if 0 <= r2 < nrows and 0 <= c2 < ncols and env.navigable[r2, c2]:
                us.append(r * ncols + c)
                vs.append(r2 * ncols + c2)
                ws.append(np.hypot(dr, dc) * WEIGHT_TABLE[env.blocked_neighbours[r2, c2]])
    g = csr_matrix((ws, (us, vs)), shape=(nrows * ncols, nrows * ncols))
    return float(dijkstra(g, indices=a[0] * ncols + a[1])[b[0] * ncols + b[1]])


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from([4, 8]))
def test_square_grid_astar_is_optimal(seed: int, conn: int) -> None:
    """The square-grid baselines (eq. 9 diagonals) find the cost scipy's Dijkstra finds on the same graph."""
    _, env = random_env(seed, side=4.0, square=conn)
    a, b = random_navigable_cells(env, seed + 1)
    ref = square_dijkstra(env, conn, a, b)
    try:
        got = astar(env, a, b, f"square{conn}")  # type: ignore[arg-type]
    except NoPathError:
        assert ref == np.inf
        return
    assert got.cost == pytest.approx(ref)
    assert env.navigable[got.rows, got.cols].all()
    assert path_cost(env, got, diagonal=conn == 8) == pytest.approx(got.cost)


def test_closed_basin_is_unreachable() -> None:
    """A lake enclosed by land: NoPathError naming both points."""
    import shapely

    from tests.maps import FRAME
    from usvmission.charts.navigable import NavigableArea
    from usvmission.grid.costs import build_environment
    from usvmission.grid.hexgrid import HexGrid

    sea = shapely.box(0, 0, 100, 100)
    ring = shapely.difference(shapely.Point(50, 50).buffer(30), shapely.Point(50, 50).buffer(20))
    water = shapely.difference(sea, ring)
    area = NavigableArea(FRAME, water, ring, shapely.Polygon(), sea)
    env = build_environment(area, HexGrid.covering((0, 0, 100, 100), 2.0, FRAME))
    inside = env.grid.cell_of(50, 50)
    outside = env.grid.cell_of(5, 5)
    with pytest.raises(NoPathError, match="task 3 is unreachable from start"):
        astar(env, (int(inside[0]), int(inside[1])), (int(outside[0]), int(outside[1])), names=("start", "task 3"))


def test_one_to_many_matches_pairwise() -> None:
    """Multi-target Dijkstra gives the pairwise A* costs."""
    _, env = random_env(7)
    cells = random_navigable_cells(env, 3, k=6)
    many = one_to_many(env, cells[0], cells[1:])
    for cell, got in zip(cells[1:], many):
        try:
            ref = astar(env, cells[0], cell)
        except NoPathError:
            assert got is None
            continue
        assert got is not None and got.cost == pytest.approx(ref.cost)


@settings(max_examples=120, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 10_000), st.floats(1.0, 30.0), st.floats(1.0, 30.0))
def test_the_penalty_depth_heuristic_keeps_the_search_optimal(map_seed: int, pair_seed: int, caution: float,
                                                               avoid: float) -> None:
    """Whole regions penalised (caution and avoided discs, any factors): guided A* costs what Dijkstra does."""
    from dataclasses import replace

    _, env = random_env(map_seed)
    rng = np.random.default_rng(map_seed + 1)
    rows, cols = np.indices(env.navigable.shape)
    level = np.zeros(env.navigable.shape, dtype=np.uint8)
    for lv in (1, 2, 1, 2):
        r0, c0, rad = rng.integers(0, rows.shape[0]), rng.integers(0, rows.shape[1]), rng.integers(3, 25)
        level[(rows - r0) ** 2 + (cols - c0) ** 2 < rad * rad] = lv
    env = replace(env, penalty=level, factors=(1.0, caution, avoid))
    depth, _ = env.penalty_depth
    assert depth.shape[0] >= 1 or min(caution, avoid) <= 1.0
    pairs = [random_navigable_cells(env, pair_seed)]
    inside = np.argwhere(env.navigable & (level > 0))
    if len(inside) >= 2:  # both ends inside penalised water: the search takes the depth bound
        pick = np.random.default_rng(pair_seed).choice(len(inside), 2, replace=False)
        pairs.append(tuple((int(r), int(c)) for r, c in inside[pick]))
        assert _needs_depth(env, pairs[-1][0][0] * env.grid.ncols + pairs[-1][0][1], np.array([0]), "guided")
    for a, b in pairs:
        try:
            fast = astar(env, a, b, "guided")
        except NoPathError:
            with pytest.raises(NoPathError):
                astar(env, a, b, "dijkstra")
            continue
        assert fast.cost == pytest.approx(astar(env, a, b, "dijkstra").cost, rel=1e-9)
