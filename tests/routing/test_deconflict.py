"""Boats in space and time: the exact nearest approach, and the waits that keep them apart."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.routing.deconflict import (
    SLACK_STEP_S,
    TimedTrack,
    deconflict,
    nearest_approach,
    wait_distances,
)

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


@settings(max_examples=40, deadline=None)
@given(a=routes, b=routes, va=st.floats(0.5, 6), vb=st.floats(0.5, 6), depart=st.floats(0, 100),
       slack=st.integers(1, 60), waits=st.integers(0, 40))
def test_every_waits_approach_from_one_sampling_is_the_approach_of_that_wait(a, b, va, vb, depart, slack, waits) -> None:  # type: ignore[no-untyped-def]
    ta = TimedTrack.sailed("a", np.array(a), va)
    tb = TimedTrack.sailed("b", np.array(b), vb, depart_s=depart)
    table = wait_distances(ta, tb, waits, float(slack))
    each = [nearest_approach(ta.delayed(w * SLACK_STEP_S), tb, float(slack)).distance_m for w in range(waits + 1)]
    assert np.allclose(table, each, atol=1e-6)


@settings(max_examples=40, deadline=None)
@given(a=routes, b=routes, va=st.floats(0.5, 6), vb=st.floats(0.5, 6), depart=st.floats(0, 100),
       slack=st.floats(1, 60), shift=st.floats(-1, 1))
def test_a_slack_keeps_apart_a_boat_that_runs_that_much_off_its_time(a, b, va, vb, depart, slack, shift) -> None:  # type: ignore[no-untyped-def]
    """The exact approach of a boat late or early by up to the slack is never nearer than the slack's approach says,
    to the sampling's bound; and more slack never makes two boats farther apart."""
    ta = TimedTrack.sailed("a", np.array(a), va)
    tb = TimedTrack.sailed("b", np.array(b), vb, depart_s=depart)
    robust = nearest_approach(ta, tb, slack).distance_m
    bound = 0.5 * SLACK_STEP_S * (ta.top_speed_mps + tb.top_speed_mps)
    assert nearest_approach(ta.delayed(shift * slack), tb).distance_m >= robust - bound - 1e-6
    assert nearest_approach(ta, tb, slack / 2).distance_m >= robust - 1e-9


def test_boats_crossing_forty_seconds_apart_are_parted_when_one_may_run_thirty_seconds_late() -> None:
    """Two boats cross (500, 0) 40 s apart: at their times they keep 50 m, but one 30 s late comes 14 m from the
    other; with a 30 s slack the deconfliction parts them so that neither 30 s off its time comes near."""
    east = TimedTrack.sailed("east", np.array([(0.0, 0.0), (1000.0, 0.0)]), 2.0)
    north = TimedTrack.sailed("north", np.array([(500.0, -580.0), (500.0, 500.0)]), 2.0)
    assert nearest_approach(east, north).distance_m >= 50.0
    assert nearest_approach(east, north, 30.0).distance_m < 15.0
    assert not deconflict([east, north], separation_m=50.0).conflicts and \
        deconflict([east, north], separation_m=50.0).waits_s == (0.0, 0.0)
    parted = deconflict([east, north], separation_m=50.0, slack_s=30.0)
    assert not parted.conflicts and max(parted.waits_s) >= 30.0
    late = [t.delayed(w) for t, w in zip((east, north), parted.waits_s)]
    for shift in np.linspace(-30.0, 30.0, 61):
        assert nearest_approach(late[0].delayed(shift), late[1]).distance_m >= 50.0 - 2.0


def test_boats_launched_from_one_place_leave_one_after_the_other_and_are_apart_once_away() -> None:
    """Two boats start side by side (one slipway) and go the same way: they are not judged while both are still
    leaving it; the one with less to do waits until the other is away, and from then on they keep apart."""
    ramp = np.array([0.0, 0.0])
    far = TimedTrack.sailed("far", np.array([ramp, (1000.0, 0.0), (1000.0, 600.0)]), 2.0)
    near = TimedTrack.sailed("near", np.array([ramp + (5.0, 0.0), (800.0, 0.0)]), 2.0)
    assert nearest_approach(far, near).distance_m < 10.0  # judged as before: side by side at the start
    parted = deconflict([far, near], separation_m=50.0)
    assert not parted.conflicts and parted.waits_s[0] == 0.0 and parted.waits_s[1] > 0.0
    late = near.delayed(parted.waits_s[1])
    t = np.arange(0.0, max(far.end_s, late.end_s), 0.25)
    pf, pn = far.at(t), late.at(t)

    def gone(p: np.ndarray) -> np.ndarray:  # has been 50 m from both starts
        return np.maximum.accumulate(np.minimum(np.hypot(*(p - ramp).T), np.hypot(*(p - ramp - (5.0, 0.0)).T)) >= 50.0)

    away = gone(pf) | gone(pn)  # either boat away from the ramp
    assert np.hypot(*(pf - pn).T)[away].min() >= 50.0 - 1.0  # to the sampling's bound
    # boats that start apart are judged all the time, as before
    apart = TimedTrack.sailed("apart", np.array([(0.0, 300.0), (1000.0, 300.0)]), 2.0)
    assert nearest_approach(far, apart, 0.0, 50.0).distance_m == nearest_approach(far, apart).distance_m
