"""The improved A* and its baselines: admissibility, validity, counters, errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.maps import penalised, random_env, random_navigable_cells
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


def assert_as_cheap_as_dijkstra(env, pairs, methods: tuple[str, ...]) -> None:  # type: ignore[no-untyped-def]
    """Each method finds, for each pair, a path from end to end that costs what Dijkstra's does (or none where
    Dijkstra finds none)."""
    for a, b in pairs:
        try:
            ref = astar(env, a, b, "dijkstra")
        except NoPathError:
            for method in methods:
                with pytest.raises(NoPathError):
                    astar(env, a, b, method)  # type: ignore[arg-type]
            continue
        for method in methods:
            got = astar(env, a, b, method)  # type: ignore[arg-type]
            assert got.cost == pytest.approx(ref.cost, rel=1e-12)
            assert (got.rows[0], got.cols[0]) == a and (got.rows[-1], got.cols[-1]) == b


@settings(max_examples=120, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 10_000), st.floats(1.0, 30.0), st.floats(1.0, 30.0))
def test_the_penalty_depth_heuristic_keeps_the_search_optimal(map_seed: int, pair_seed: int, caution: float,
                                                               avoid: float) -> None:
    """Whole regions penalised (caution and avoided discs, any factors): guided A* costs what Dijkstra does."""
    _, env = random_env(map_seed)
    env = penalised(env, map_seed + 1, (1.0, caution, avoid))
    level = env.penalty
    depth, _ = env.penalty_depth
    assert depth.shape[0] >= 1 or min(caution, avoid) <= 1.0
    pairs = [random_navigable_cells(env, pair_seed)]
    inside = np.argwhere(env.navigable & (level > 0))
    if len(inside) >= 2:  # both ends inside penalised water: the search takes the depth bound
        pick = np.random.default_rng(pair_seed).choice(len(inside), 2, replace=False)
        pairs.append(tuple((int(r), int(c)) for r, c in inside[pick]))
        assert _needs_depth(env, pairs[-1][0][0] * env.grid.ncols + pairs[-1][0][1], np.array([0]), "guided")
    assert_as_cheap_as_dijkstra(env, pairs, ("guided",))


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 10_000), st.integers(1, 6), st.booleans(), st.floats(0, 2 * np.pi))
def test_the_landmark_bound_keeps_the_search_optimal(map_seed: int, pair_seed: int, count: int, areas: bool,
                                                      lane_deg: float) -> None:
    """With landmarks (and caution and avoided discs, where the depth bound joins them, and a one-way lane the
    fields do not see), guided and hex A* cost what Dijkstra does, forwards and, from a goal deeper in an area,
    backwards."""
    from dataclasses import replace

    _, env = random_env(map_seed)
    lane = np.zeros(env.navigable.shape, dtype=np.uint8)
    lane[10:18, :] = 1
    dirs = np.array([[0.0, 0.0], [np.cos(lane_deg), np.sin(lane_deg)]])  # row 0: no lane (as lane_layer makes)
    env = replace(penalised(env, map_seed) if areas else env, landmark_count=count, lane=lane, lane_dirs=dirs)
    assert env.landmarks is not None and env.landmarks.fields.shape[0] == count
    pairs = [random_navigable_cells(env, pair_seed), random_navigable_cells(env, pair_seed + 1)]
    assert_as_cheap_as_dijkstra(env, pairs, ("guided", "hex"))


def test_landmarks_cut_the_cells_a_search_round_land_expands() -> None:
    """On a real cell, pairs that must go round land: the landmark bound expands a fraction of the cells, and the
    routes planned with it are in charted water."""
    from dataclasses import replace

    import shapely

    from tests.conftest import shared_cell
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.routing.route import plan_route
    from usvmission.units import HexSide
    from usvmission.vessel import VesselProfile

    chart = read_chart(shared_cell("US5WA22M.000"))
    # the buoy clearance of the pairs this bound was measured on (it became the hazard clearance by default in issue
    # 32; with it the same draw gives a mean of 0.51: other water, other pairs)
    vessel = VesselProfile(draft_m=2.0, hazard_clearance_m=20.0, buoy_clearance_m=5.0)
    model = build_model(chart, vessel, HexSide(15, "m"))
    plain = replace(model.env, landmark_count=0)
    marked = replace(model.env, landmark_count=6)
    with_marks = replace(model, env=marked)
    legs: list[list[tuple[float, float]]] = []

    def latlon(cell: tuple[int, int]) -> tuple[float, float]:
        lon, lat = model.frame.to_lonlat(*model.grid.centre(*cell))
        return float(lat), float(lon)

    assert plain.landmarks is None and marked.landmarks is not None
    ncols = model.grid.ncols
    water = np.flatnonzero(np.isfinite(marked.landmarks.fields[0]))  # the largest connected water
    rng = np.random.default_rng(3)
    ratios: list[float] = []
    while len(ratios) < 12:
        a, b = (divmod(int(v), ncols) for v in rng.choice(water, 2))
        if offset_distance(*a, *b) < 0.3 * max(model.grid.shape):
            continue
        p, m = astar(plain, a, b), astar(marked, a, b)
        assert m.cost == pytest.approx(p.cost, rel=1e-12)
        if len(p) - 1 >= 1.05 * offset_distance(*a, *b):  # the way round land is longer than the straight line
            ratios.append(m.extended / p.extended)
            if len(ratios) <= 4:
                legs.append(plan_route(with_marks, latlon(a), latlon(b)).waypoints_latlon)
    assert float(np.mean(ratios)) < 0.5, ratios
    # the routes a user gets from those searches, judged from the chart's own features: off LNDARE, in DEPARE or
    # DRGARE charted at least the vessel's depth
    land = shapely.union_all(chart.layer("LNDARE").of_dimension(2).geometries)
    deep = shapely.union_all([g for name in ("DEPARE", "DRGARE") for g, d in
                              zip(chart.layer(name).geometries, chart.layer(name).attributes["DRVAL1"])
                              if d is not None and d >= vessel.required_depth_m])
    for way in legs:
        line = shapely.LineString([(lon, lat) for lat, lon in way])
        assert not shapely.intersects(line, land) and shapely.covers(deep, line)
