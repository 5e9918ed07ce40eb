"""Eq. (1), (3), (4), (5), (12) and point lookup of the even-r hex grid."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from usvmission.geo import LocalFrame
from usvmission.grid.hexgrid import (
    CUBE_DIRECTIONS,
    HexGrid,
    cube_distance,
    cube_to_offset,
    offset_distance,
    offset_to_cube,
)

coord = st.integers(-10_000, 10_000)
GRID = HexGrid(0.0, 0.0, 7.5, 400, 400, LocalFrame(0, 0, "lonlat"))


@given(coord, coord)
def test_offset_cube_offset_is_identity(row: int, col: int) -> None:
    """Eq. (5) then eq. (4) gives the cell back, and eq. (3) holds."""
    x, y, z = offset_to_cube(row, col)
    assert int(x + y + z) == 0
    r2, c2 = cube_to_offset(x, y, z)
    assert (int(r2), int(c2)) == (row, col)


def test_paper_worked_values() -> None:
    """Eq. (5) on the even-r layout: row 1 starts half a cell left of row 0."""
    assert [int(v) for v in offset_to_cube(0, 0)] == [0, 0, 0]
    assert [int(v) for v in offset_to_cube(1, 0)] == [-1, 0, 1]
    assert [int(v) for v in offset_to_cube(2, 3)] == [2, -4, 2]


@given(st.integers(1, 398), st.integers(1, 398))
def test_neighbours_are_at_distance_one_and_symmetric(row: int, col: int) -> None:
    """Six neighbours, each at cube distance 1 (eq. 12), each listing the cell back."""
    nbrs = GRID.neighbours(row, col)
    assert len(set(nbrs)) == 6
    for r, c in nbrs:
        assert int(offset_distance(row, col, r, c)) == 1
        assert (row, col) in GRID.neighbours(r, c)


@given(st.integers(1, 398), st.integers(1, 398))
def test_cube_neighbours_are_geometric_neighbours(row: int, col: int) -> None:
    """Eq. (1) centres agree with eq. (4)/(5): cube neighbours lie sqrt(3)*side away."""
    x, y, z = offset_to_cube(row, col)
    cx, cy = GRID.centre(row, col)
    for dx, dy, dz in CUBE_DIRECTIONS:
        r, c = cube_to_offset(x + dx, y + dy, z + dz)
        nx, ny = GRID.centre(r, c)
        assert math.isclose(math.hypot(float(nx - cx), float(ny - cy)), GRID.step, rel_tol=1e-12)


@given(st.integers(0, 399), st.integers(0, 399), st.floats(0, 0.999), st.floats(0, 2 * math.pi))
def test_point_lookup_finds_the_containing_hex(row: int, col: int, frac: float, ang: float) -> None:
    """A point inside a hex's inscribed circle maps to that hex."""
    cx, cy = GRID.centre(row, col)
    r = frac * GRID.side * math.sqrt(3) / 2
    rr, cc = GRID.cell_of(cx + r * math.cos(ang), cy + r * math.sin(ang))
    assert (int(rr), int(cc)) == (row, col)


def test_cube_distance_matches_bfs() -> None:
    """Eq. (12) equals the breadth-first step count on the grid."""
    grid = HexGrid(0, 0, 1.0, 30, 30, LocalFrame(0, 0, "lonlat"))
    start = (15, 15)
    dist = {start: 0}
    frontier = [start]
    while frontier:
        nxt = []
        for cell in frontier:
            for n in grid.neighbours(*cell):
                if n not in dist:
                    dist[n] = dist[cell] + 1
                    nxt.append(n)
        frontier = nxt
    cells = np.array(list(dist))
    expect = np.array(list(dist.values()))
    got = offset_distance(15, 15, cells[:, 0], cells[:, 1])
    # BFS on a bounded grid may be longer only near the edges; the interior must agree
    interior = (np.abs(cells[:, 0] - 15) < 8) & (np.abs(cells[:, 1] - 15) < 8)
    assert np.array_equal(got[interior], expect[interior])
    assert int(cube_distance((0, 0, 0), (3, -1, -2))) == 3


def test_polygon_of_cell_has_side_and_centre() -> None:
    """Cell polygons are regular hexes of the grid's side around eq. (1) centres."""
    poly = GRID.polygons([3], [4])[0]
    assert math.isclose(poly.area, GRID.cell_area, rel_tol=1e-9)
    cx, cy = GRID.centre(3, 4)
    assert math.isclose(poly.centroid.x, float(cx)) and math.isclose(poly.centroid.y, float(cy))
