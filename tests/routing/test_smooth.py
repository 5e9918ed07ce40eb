"""Smoothing: clear of unnavigable geometry, no less safe, endpoints kept."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.maps import random_env, random_navigable_cells
from usvmission.errors import NoPathError
from usvmission.grid.costs import WEIGHT_TABLE
from usvmission.grid.raster import segment_cells
from usvmission.routing.search import astar
from usvmission.routing.smooth import (
    Checker,
    SmoothParams,
    raw_points,
    refine,
    smooth_paper,
)


def max_touched_weight(env, xy) -> float:  # type: ignore[no-untyped-def]
    worst = 0.0
    for p, q in zip(xy[:-1], xy[1:]):
        r, c = segment_cells(env.grid, *p, *q)
        worst = max(worst, float(WEIGHT_TABLE[env.blocked_neighbours[r, c]].max()))
    return worst


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 10_000), st.booleans())
def test_smoothing_is_safe(map_seed: int, pair_seed: int, do_refine: bool) -> None:
    """Every smoothed segment lies inside the water (checked by shapely), no riskier than the raw path."""
    area, env = random_env(map_seed)
    a, b = random_navigable_cells(env, pair_seed)
    try:
        path = astar(env, a, b)
    except NoPathError:
        return
    start = np.array(env.grid.centre(*a), dtype=float)
    goal = np.array(env.grid.centre(*b), dtype=float)
    pts = raw_points(env, path.rows, path.cols, start, goal)
    weights = WEIGHT_TABLE[env.blocked_neighbours[path.rows, path.cols]]
    checker = Checker(env)
    idx = smooth_paper(checker, pts, weights)
    xy = pts[idx]
    if do_refine:
        idx, xy = refine(checker, pts, weights, idx, SmoothParams())
    assert np.allclose(xy[0], start) and np.allclose(xy[-1], goal)
    line = shapely.LineString(xy) if len(xy) > 1 else shapely.Point(xy[0])
    assert shapely.covers(area.water, line), "a smoothed segment leaves the navigable water"
    assert max_touched_weight(env, xy) <= max_touched_weight(env, pts) + 1e-12
    raw_len = float(np.hypot(*np.diff(pts, axis=0).T).sum())
    new_len = float(np.hypot(*np.diff(xy, axis=0).T).sum())
    assert new_len <= raw_len + 1e-9


def test_segment_clipping_a_corner_is_rejected() -> None:
    """A segment that grazes a hex it must not touch is refused, even between navigable centres."""
    _, env = random_env(1)
    checker = Checker(env)
    blocked = np.argwhere(~env.navigable)
    r, c = (int(v) for v in blocked[len(blocked) // 2])
    cx, cy = (float(v) for v in env.grid.centre(r, c))
    top = np.array([cx, cy + env.grid.side * 0.999])  # just inside the hex's top vertex
    p = top + np.array([-50.0, 0.0])
    q = top + np.array([50.0, 0.0])
    assert checker.max_weight(p, q) == np.inf


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.floats(0, 1), st.floats(0, 1), st.floats(0, 1), st.floats(0, 1))
def test_run_skipping_segment_test_equals_brute_force(map_seed: int, u1: float, v1: float, u2: float, v2: float) -> None:
    """The segment test that skips clear blocks and runs gives the max weight of every touched cell, exactly."""
    _, env = random_env(map_seed, side=0.5)
    x0, y0, x1, y1 = env.grid.bounds()
    p = np.array([x0 + u1 * (x1 - x0), y0 + v1 * (y1 - y0)])
    q = np.array([x0 + u2 * (x1 - x0), y0 + v2 * (y1 - y0)])
    r, c = segment_cells(env.grid, *p, *q)
    inside = (r >= 0) & (r < env.grid.nrows) & (c >= 0) & (c < env.grid.ncols)
    if not inside.all() or not env.navigable[r, c].all():
        expected = np.inf
    else:
        expected = float(env.cost_table[env.cost_class[r, c]].max())
    assert Checker(env).max_weight(p, q) == expected
    assert env.clear_runs.any() and env.clear_blocks.any()  # the skipping is exercised


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 10_000))
def test_compiled_paper_smoothing_equals_the_python_loop(map_seed: int, pair_seed: int) -> None:
    """The compiled greedy keeps exactly the waypoints the paper's loop (written out here) keeps."""
    _, env = random_env(map_seed, side=0.5)
    a, b = random_navigable_cells(env, pair_seed)
    try:
        path = astar(env, a, b)
    except NoPathError:
        return
    cx, cy = env.grid.centre(path.rows, path.cols)
    pts = np.column_stack([cx, cy])
    weights = env.weights_at(path.rows, path.cols)
    checker = Checker(env)
    keep, start, j = [0], 0, 2
    while j < len(pts):
        if checker.ok(pts[start], pts[j], float(weights[start : j + 1].max())):
            j += 1
            continue
        start = j - 1
        keep.append(start)
        j = start + 2
    if len(pts) > 1:
        keep.append(len(pts) - 1)
    expected = keep if len(pts) > 2 else list(range(len(pts)))
    assert smooth_paper(checker, pts, weights).tolist() == expected
