"""Labelling (any part touching) against brute-force shapely, and eq. (2) weights."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.geo import LocalFrame
from usvmission.grid.costs import WEIGHT_TABLE, count_blocked_neighbours, label_cells
from usvmission.grid.hexgrid import HexGrid
from usvmission.grid.squaregrid import SquareGrid

FRAME = LocalFrame(0, 0, "lonlat")


def brute_force(grid, water):  # type: ignore[no-untyped-def]
    """(must be navigable, may be navigable): shapely covers() against water shrunk and grown by 1e-9 side."""
    rows, cols = np.indices(grid.shape)
    polys = grid.polygons(rows.ravel(), cols.ravel())
    eps = 1e-9 * grid.side
    must = shapely.covers(shapely.buffer(water, -eps, join_style="mitre"), polys).reshape(grid.shape)
    may = shapely.covers(shapely.buffer(water, eps, join_style="mitre"), polys).reshape(grid.shape)
    return must, may


def assert_labels(got, grid, water):  # type: ignore[no-untyped-def]
    must, may = brute_force(grid, water)
    assert not (must & ~got).any(), "a cell inside water was labelled unnavigable"
    assert not (got & ~may).any(), "a cell touching unnavigable area was labelled navigable"
    assert (must != may).sum() <= 0.01 * got.size


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**31), st.sampled_from([0, 1]))
def test_labels_equal_brute_force_on_random_maps(seed: int, kind: int) -> None:
    """Random islands and rocks: the kernel labels equal shapely's covers() per cell polygon."""
    rng = np.random.default_rng(seed)
    sea = shapely.box(0, 0, 100, 80)
    blobs = [shapely.Point(*rng.uniform(0, 100, 2)).buffer(rng.uniform(0.5, 12), quad_segs=rng.integers(1, 6))
             for _ in range(rng.integers(1, 8))]
    water = shapely.difference(sea, shapely.union_all(blobs))
    side = float(rng.uniform(1.0, 4.0))
    grid = (HexGrid if kind == 0 else SquareGrid).covering((0, 0, 100, 80), side, FRAME)
    got = label_cells(grid, water)
    assert_labels(got, grid, water)


def test_cell_touching_a_corner_is_unnavigable() -> None:
    """A cell whose centre is in water but whose corner clips land is unnavigable (not centre-only)."""
    grid = HexGrid(0, 0, 1.0, 10, 10, FRAME)
    cx, cy = (float(v) for v in grid.centre(5, 5))
    corner = (cx, cy + 1.0)  # top vertex of the pointy-top hex
    land = shapely.Point(corner[0], corner[1] + 0.05).buffer(0.1)
    water = shapely.difference(shapely.box(-5, -30, 30, 5), land)
    assert shapely.contains(water, shapely.Point(cx, cy))
    assert not label_cells(grid, water)[5, 5]


def test_weight_eq2_on_hand_made_map() -> None:
    """w = 1 + n^2/4 with n unnavigable neighbours; off-grid neighbours count as unnavigable."""
    grid = HexGrid(0, 0, 1.0, 5, 5, FRAME)
    nav = np.ones((5, 5), dtype=bool)
    nav[2, 2] = False
    n = count_blocked_neighbours(grid, nav)
    for r, c in grid.neighbours(2, 2):
        assert n[r, c] == 1 and WEIGHT_TABLE[n[r, c]] == 1.25
    assert n[2, 0] == 1  # even row (shifted right), left edge: one off-grid neighbour
    assert n[1, 0] == 3  # odd row, left edge: three off-grid neighbours
    assert n[0, 0] == 3 and WEIGHT_TABLE[3] == 1 + 9 / 4
    nav[:] = False
    nav[2, 2] = True
    assert count_blocked_neighbours(grid, nav)[2, 2] == 6 and WEIGHT_TABLE[6] == 10.0


@pytest.mark.parametrize("side", [0.002, 0.004])
def test_demo_model_labels_equal_brute_force(demo_chart, side: float) -> None:  # type: ignore[no-untyped-def]
    """On the demo chart in the paper's degree layout, every cell agrees with brute force."""
    from usvmission.grid.model import build_model
    from usvmission.units import HexSide
    from usvmission.vessel import VesselProfile

    model = build_model(demo_chart, VesselProfile(), HexSide(side, "deg"))
    assert_labels(model.env.navigable, model.grid, model.area.water)


@pytest.mark.shared
@pytest.mark.parametrize("name", ["US5AK3MM.000", "US5OH10M.000", "US4MD81M.000", "US5WA22M.000", "GB5X01SW.000"])
def test_real_cell_labels_equal_brute_force(name: str) -> None:
    """On every real cell (about 4000 cells each), the kernel labels agree with shapely's covers() per hex."""
    import math

    from tests.conftest import shared_cell
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.units import HexSide
    from usvmission.vessel import VesselProfile

    chart = read_chart(shared_cell(name))
    probe = build_model(chart, VesselProfile(), HexSide(400, "m"))
    x0, y0, x1, y1 = shapely.bounds(probe.area.coverage)
    side = math.sqrt((x1 - x0) * (y1 - y0) / (2.6 * 4000))
    model = build_model(chart, VesselProfile(), HexSide(side, "m"))
    assert 0 < model.env.navigable.sum() < model.grid.size
    assert_labels(model.env.navigable, model.grid, model.area.water)
