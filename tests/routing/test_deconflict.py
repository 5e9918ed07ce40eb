"""Boats in space and time: the exact nearest approach, and the waits that keep them apart."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.routing.deconflict import TimedTrack, deconflict, nearest_approach

coords = st.floats(-1000, 1000, allow_nan=False)
routes = st.lists(st.tuples(coords, coords), min_size=1, max_size=6)


@settings(max_examples=60, deadline=None)
@given(a=routes, b=routes, va=st.floats(0.5, 6), vb=st.floats(0.5, 6), wait=st.floats(0, 300),
       hold=st.floats(0, 120))
def test_the_nearest_approach_is_exact_against_dense_sampling(a, b, va, vb, wait, hold) -> None:  # type: ignore[no-untyped-def]
    ta = TimedTrack.sailed("a", np.array(a), va, {len(a) // 2: hold})
    tb = TimedTrack.sailed("b", np.array(b), vb, depart_s=wait)
    got = nearest_approach(ta, tb)
    end = max(ta.end_s, tb.end_s) + 10
    dt = 0.05
    t = np.arange(-10.0, end, dt)
    sampled = np.hypot(*(ta.at(t) - tb.at(t)).T).min()
    assert got.distance_m <= sampled + 1e-6  # never nearer than it is...
    assert got.distance_m >= sampled - (va + vb) * dt  # ...and no sample is nearer than it says
    # the boats are where it says at the time it says
    assert np.allclose(ta.at(np.array([got.t_s]))[0], got.a_xy_m) and np.allclose(tb.at(np.array([got.t_s]))[0], got.b_xy_m)


def test_a_boat_is_at_its_start_before_it_leaves_and_at_its_end_once_done() -> None:
    t = TimedTrack.sailed("a", np.array([(0.0, 0.0), (100.0, 0.0)]), 2.0, {1: 30.0}, depart_s=10.0)
    assert t.end_s == pytest.approx(90.0)
    assert np.allclose(t.at(np.array([0.0, 10.0, 35.0, 60.0, 75.0, 500.0])),
                       [(0, 0), (0, 0), (50, 0), (100, 0), (100, 0), (100, 0)])


def test_two_boats_crossing_at_one_time_are_parted_by_a_wait_of_the_shorter() -> None:
    """Two boats cross at (500, 0) at the same moment; the one with less to do waits, the makespan stays."""
    long = TimedTrack.sailed("long", np.array([(0.0, 0.0), (1000.0, 0.0), (1000.0, 800.0)]), 2.0)
    short = TimedTrack.sailed("short", np.array([(500.0, -500.0), (500.0, 500.0)]), 2.0)
    assert nearest_approach(long, short).distance_m == pytest.approx(0.0, abs=1e-6)
    parted = deconflict([long, short], separation_m=50.0)
    assert parted.waits_s[0] == 0.0 and parted.waits_s[1] > 0.0
    assert parted.nearest_m >= 50.0 and not parted.conflicts
    assert parted.waits_s[1] <= 60.0  # the least wait by 10 s steps: 50 m at 2 m/s each way is 25-36 s


def test_boats_that_end_nearer_than_the_separation_are_reported() -> None:
    a = TimedTrack.sailed("a", np.array([(0.0, 0.0), (500.0, 0.0)]), 2.0)
    b = TimedTrack.sailed("b", np.array([(0.0, 300.0), (500.0, 10.0)]), 2.0)
    parted = deconflict([a, b], separation_m=50.0, max_wait_s=600.0)
    assert [(p.a, p.b) for p in parted.conflicts] == [("a", "b")]
    assert parted.conflicts[0].distance_m == pytest.approx(10.0)
