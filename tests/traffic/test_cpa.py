"""CPA/TCPA against a closed-form reference and dense sampling (hypothesis), and the timed-track approach."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from usvmission.traffic.cpa import cpa_tcpa, straight_track, timeline_cpa

coord = st.floats(-5000, 5000, allow_nan=False)
speed = st.floats(-15, 15, allow_nan=False)


def _sampled(own, other, n: int = 20001):  # type: ignore[no-untyped-def]
    t0, t1 = max(own[0][0], other[0][0]), min(own[0][-1], other[0][-1])
    t = np.linspace(t0, t1, n)
    ax, ay = np.interp(t, *own[:2]), np.interp(t, own[0], own[2])
    bx, by = np.interp(t, *other[:2]), np.interp(t, other[0], other[2])
    d = np.hypot(bx - ax, by - ay)
    k = int(np.argmin(d))
    return float(d[k]), float(t[k]), float(t[1] - t[0]) if n > 1 else 0.0


@given(coord, coord, speed, speed)
def test_cpa_tcpa_is_the_textbook_closed_form(dx: float, dy: float, vx: float, vy: float) -> None:
    cpa, tcpa = cpa_tcpa(dx, dy, vx, vy)
    v2 = vx * vx + vy * vy
    t = -(dx * vx + dy * vy) / v2 if v2 > 0 else 0.0
    assert float(tcpa) == (0.0 if v2 == 0 else t) or math.isclose(float(tcpa), t, rel_tol=1e-9, abs_tol=1e-9)
    ahead = max(t, 0.0)
    assert math.isclose(float(cpa), math.hypot(dx + vx * ahead, dy + vy * ahead), rel_tol=1e-9, abs_tol=1e-6)
    assert float(cpa) <= math.hypot(dx, dy) + 1e-9


@given(coord, coord, speed, speed, coord, coord, speed, speed)
@settings(max_examples=200)
def test_two_straight_tracks_meet_where_dense_sampling_finds_them(x1: float, y1: float, u1: float, v1: float,
                                                                  x2: float, y2: float, u2: float, v2: float) -> None:
    own = straight_track(0.0, (x1, y1), (u1, v1), 600.0)
    other = straight_track(0.0, (x2, y2), (u2, v2), 600.0)
    a = timeline_cpa(own, other)
    assert a is not None
    d, _, step = _sampled(own, other)
    rel = math.hypot(u2 - u1, v2 - v1)
    assert a.distance_m <= d + 1e-6
    assert a.distance_m >= d - rel * step - 1e-6  # sampling can miss the minimum by at most one step's closing
    assert math.isclose(a.distance_m, math.hypot(a.other_xy_m[0] - a.own_xy_m[0], a.other_xy_m[1] - a.own_xy_m[1]),
                        abs_tol=1e-6)
    cpa, tcpa = cpa_tcpa(x2 - x1, y2 - y1, u2 - u1, v2 - v1)  # the same as the closed form within the span
    if 0.0 <= float(tcpa) <= 600.0:
        assert math.isclose(a.distance_m, float(cpa), abs_tol=1e-6)


@given(st.lists(st.tuples(coord, coord), min_size=2, max_size=6), st.lists(st.floats(1, 300), min_size=5, max_size=5),
       coord, coord, speed, speed)
@settings(max_examples=150)
def test_a_route_of_legs_against_a_ship_matches_sampling_and_is_symmetric(pts, legs_s, x, y, u, v) -> None:  # type: ignore[no-untyped-def]
    t = np.concatenate([[0.0], np.cumsum(legs_s[: len(pts) - 1])])
    own = (t, np.array([p[0] for p in pts]), np.array([p[1] for p in pts]))
    other = straight_track(-100.0, (x, y), (u, v), float(t[-1]) + 100.0)
    a = timeline_cpa(own, other)
    b = timeline_cpa(other, own)
    assert a is not None and b is not None
    assert math.isclose(a.distance_m, b.distance_m, abs_tol=1e-6)  # the time may differ where the distance is flat
    d, _, step = _sampled(own, other, 40001)
    fastest = max(np.max(np.hypot(np.diff(own[1]), np.diff(own[2])) / np.diff(t)), 0.0) + math.hypot(u, v)
    assert d - fastest * step - 1e-6 <= a.distance_m <= d + 1e-6
    assert 0.0 <= a.time_s <= t[-1]


def test_tracks_that_do_not_overlap_in_time_have_no_approach() -> None:
    assert timeline_cpa(([0.0, 10.0], [0.0, 10.0], [0.0, 0.0]), ([20.0, 30.0], [0.0, 0.0], [0.0, 0.0])) is None


def test_the_same_crossing_point_an_hour_apart_is_no_encounter() -> None:
    """Two ships over one point, at different times: the distance is what separates them in time, not zero."""
    own = straight_track(0.0, (-1000.0, 0.0), (5.0, 0.0), 400.0)  # at (0, 0) at t = 200 s
    late = straight_track(0.0, (0.0, -1000.0 - 5.0 * 3600), (0.0, 5.0), 400.0)  # at (0, 0) an hour later
    a = timeline_cpa(own, late)
    assert a is not None and a.distance_m > 15000
    now = straight_track(0.0, (0.0, -1000.0), (0.0, 5.0), 400.0)  # at (0, 0) at the same time
    b = timeline_cpa(own, now)
    assert b is not None and b.distance_m < 1e-6 and math.isclose(b.time_s, 200.0)
