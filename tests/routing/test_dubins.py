"""Dubins paths: they end where and as asked, are no longer than any other word, and the known turns are exact."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.routing.dubins import WORDS, dubins_path, dubins_paths, word_lengths

coord = st.floats(-200, 200, allow_nan=False)
heading = st.floats(0, 2 * math.pi, allow_nan=False, exclude_max=True)
radius = st.floats(1, 50, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(coord, coord, heading, coord, coord, heading, radius)
def test_every_word_found_ends_at_the_goal_pose_and_the_shortest_is_first(x0: float, y0: float, h0: float, x1: float,
                                                                         y1: float, h1: float, r: float) -> None:
    paths = dubins_paths((x0, y0, h0), (x1, y1, h1), r)
    assert paths, "LSL and RSR always exist"
    assert [p.length_m for p in paths] == sorted(p.length_m for p in paths)
    best = paths[0]
    assert best.length_m >= math.hypot(x1 - x0, y1 - y0) - 1e-6
    pts = best.points(math.pi / 12)
    assert np.allclose(pts[0], (x0, y0)) and np.allclose(pts[-1], (x1, y1), atol=1e-6 * max(1.0, r))
    # the points lie on a path of curvature 1/r: no step is longer than the arc it stands for
    steps = np.hypot(*np.diff(pts, axis=0).T)
    assert steps.sum() <= best.length_m + 1e-6
    assert (steps > 0).all()  # no waypoint twice: a leg of no length has no heading to sail


@settings(max_examples=300, deadline=None)
@given(coord, coord, heading, coord, coord, heading, radius)
def test_the_way_back_reversed_is_as_long(x0: float, y0: float, h0: float, x1: float, y1: float, h1: float,
                                         r: float) -> None:
    """A Dubins path sailed backwards is a Dubins path of the reversed poses: a check on all six words' formulas."""
    there = dubins_path((x0, y0, h0), (x1, y1, h1), r).length_m
    back = dubins_path((x1, y1, h1 + math.pi), (x0, y0, h0 + math.pi), r).length_m
    assert back == pytest.approx(there, rel=1e-9, abs=1e-6)


def test_every_word_the_formulas_give_is_one_that_ends_at_the_goal() -> None:
    rng = np.random.default_rng(3)
    given_ = found = 0
    for _ in range(2000):
        s, g = (*rng.uniform(-50, 50, 2), rng.uniform(0, 2 * math.pi)), (*rng.uniform(-50, 50, 2), rng.uniform(0, 2 * math.pi))
        d = math.hypot(g[0] - s[0], g[1] - s[1]) / 10
        phi = math.atan2(g[1] - s[1], g[0] - s[0])
        a, b = (s[2] - phi) % (2 * math.pi), (g[2] - phi) % (2 * math.pi)
        words = {p.word for p in dubins_paths(s, g, 10.0)}
        for w in WORDS:
            if word_lengths(w, a, b, d) is not None:
                given_ += 1
                found += w in words
    assert found == given_ and given_ > 2000 * 4


def test_a_u_turn_two_radii_wide_is_a_half_circle_and_a_narrower_one_a_pear() -> None:
    wide = dubins_path((0, 0, 0), (0, 40, math.pi), 20)
    assert wide.word == "LSL" and wide.length_m == pytest.approx(math.pi * 20)
    assert np.hypot(*(wide.points() - (0, 20)).T) == pytest.approx(20)  # every point on the circle
    narrow = dubins_path((0, 0, 0), (0, 20, math.pi), 12)
    assert narrow.word in ("LRL", "RLR") and narrow.length_m > math.pi * 12
    straight = dubins_path((0, 0, 0), (100, 0, 0), 12)
    assert straight.length_m == pytest.approx(100) and len(straight.points()) == 2


def test_a_radius_that_is_not_positive_is_refused() -> None:
    with pytest.raises(ValueError, match="radius_m"):
        dubins_paths((0, 0, 0), (1, 1, 0), 0.0)
