"""Landmark cost fields: Dijkstra's costs exactly, placed on the largest water, refused where float32 would round."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.maps import penalised, random_env
from usvmission.grid import landmarks
from usvmission.grid.hexgrid import NEIGHBOURS_BY_PARITY, HexGrid


def scipy_field(env, src: int) -> np.ndarray:  # type: ignore[no-untyped-def, type-arg]
    """Independent reference: scipy's Dijkstra on the explicit hex graph (a step costs the weight entered)."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    nrows, ncols = env.grid.shape
    w = env.cost_table[env.cost_class]
    us, vs, ws = [], [], []
    for r, c in np.argwhere(env.navigable):
        for dr, dc in NEIGHBOURS_BY_PARITY[r & 1]:
            r2, c2 = r + dr, c + dc
            if 0 <= r2 < nrows and 0 <= c2 < ncols and env.navigable[r2, c2]:
                us.append(r * ncols + c)
                vs.append(r2 * ncols + c2)
                ws.append(w[r2, c2])
    g = csr_matrix((ws, (us, vs)), shape=(nrows * ncols, nrows * ncols))
    return dijkstra(g, indices=src)  # type: ignore[no-any-return]


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 10_000))
def test_cost_field_is_dijkstras(map_seed: int, src_seed: int) -> None:
    _, env = random_env(map_seed, side=3.0)
    env = penalised(env, map_seed)
    cells = np.flatnonzero(env.navigable)
    src = int(cells[np.random.default_rng(src_seed).integers(cells.size)])
    got, reached, _ = landmarks.cost_field(env.navigable, env.cost_class, env.cost_table, src)
    ref = scipy_field(env, src)
    assert np.array_equal(np.isfinite(got), np.isfinite(ref))
    assert reached == int(np.isfinite(ref).sum())
    assert np.allclose(got[np.isfinite(got)], ref[np.isfinite(ref)], rtol=0, atol=1e-9)


def test_landmarks_lie_apart_on_the_largest_water_and_their_fields_are_exact() -> None:
    _, env = random_env(7, side=2.0)
    env = penalised(env, 7)
    marks = landmarks.place_landmarks(env.navigable, env.cost_class, env.cost_table, 5)
    assert marks is not None and marks.fields.dtype == np.float32
    assert len(set(marks.cells.tolist())) == 5
    for cell, field in zip(marks.cells, marks.fields):
        ref, _, _ = landmarks.cost_field(env.navigable, env.cost_class, env.cost_table, int(cell))
        assert np.array_equal(field, ref)
        assert field[cell] == 0.0
    reach = np.isfinite(marks.fields[0])
    # the largest connected water: at least as many cells as any other landmark-free seed reaches
    others = np.flatnonzero(env.navigable.reshape(-1) & ~reach)
    if others.size:
        _, n_other, _ = landmarks.cost_field(env.navigable, env.cost_class, env.cost_table, int(others[0]))
        assert reach.sum() >= n_other
    # each landmark is the farthest (by cost) from those before it
    for i in range(1, 5):
        nearest = np.min(marks.fields[:i].astype(np.float64), axis=0)
        nearest[~reach] = -1
        assert nearest[marks.cells[i]] == nearest.max()


def test_no_landmarks_where_float32_would_round_the_costs() -> None:
    _, env = random_env(3, side=3.0)
    odd = penalised(env, 3, factors=(1.0, 1.3, 10.0))
    assert not landmarks.exact_in_float32(odd.cost_table)
    assert landmarks.place_landmarks(odd.navigable, odd.cost_class, odd.cost_table, 4) is None
    assert replace(odd, landmark_count=4).landmarks is None
    assert replace(penalised(env, 3), landmark_count=4).landmarks is not None


@pytest.mark.parametrize("cells, expected", [(10_000, 0), (landmarks.MIN_CELLS - 1, 0),
                                             (landmarks.MIN_CELLS, landmarks.LANDMARKS),
                                             (landmarks.MAX_CELLS, landmarks.LANDMARKS), (landmarks.MAX_CELLS + 1, 0)])
def test_by_default_only_large_grids_get_landmarks_and_the_memory_check_counts_them(cells: int, expected: int) -> None:
    from usvmission.grid.memory import BYTES_PER_CELL, bytes_per_cell

    assert landmarks.default_count(cells) == expected
    assert bytes_per_cell(cells) == BYTES_PER_CELL + 4 * expected


def test_a_small_grid_gets_none_unless_asked() -> None:
    _, env = random_env(1, side=5.0)
    assert isinstance(env.grid, HexGrid) and env.landmarks is None
    assert replace(env, landmark_count=2).landmarks is not None
