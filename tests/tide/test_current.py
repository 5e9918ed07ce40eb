"""Currents: over-ground speed against the vector triangle, fields from CSV, and leg times in closed form."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from usvmission.errors import CurrentError, TideFileError
from usvmission.tide.current import (
    constant_current,
    over_ground_mps,
    parse_current,
    read_current,
    sail_times_s,
    vector_mps,
)
from usvmission.tide.source import parse_time_s


@settings(max_examples=200, deadline=None)
@given(bearing=st.floats(0, 360), speed=st.floats(0.5, 10), c=st.floats(0, 3), toward=st.floats(0, 360))
def test_the_boat_through_the_water_plus_the_current_makes_the_track_at_the_ground_speed(
        bearing: float, speed: float, c: float, toward: float) -> None:
    e, n = vector_mps(c, toward)
    ux, uy = math.sin(math.radians(bearing)), math.cos(math.radians(bearing))
    across = e * uy - n * ux
    along = e * ux + n * uy
    assume(across * across < 0.95 * speed * speed and along + math.sqrt(speed * speed - across * across) > 0.01)
    g = over_ground_mps(bearing, speed, e, n)
    wx, wy = g * ux - e, g * uy - n  # what the boat does through the water
    assert math.hypot(wx, wy) == pytest.approx(speed, rel=1e-9) and g > 0


def test_a_current_the_boat_cannot_stem_or_hold_across_is_refused() -> None:
    with pytest.raises(CurrentError, match="cannot hold it"):
        over_ground_mps(0.0, 2.0, *vector_mps(2.5, 90.0))
    with pytest.raises(CurrentError, match="makes no way"):
        over_ground_mps(0.0, 2.0, *vector_mps(2.5, 180.0))


def test_leg_times_with_the_current_along_and_across_are_the_closed_forms() -> None:
    north = [(10.0, 20.0), (10.05, 20.0)]  # about 5.53 km due north
    length = sail_times_s(north, 0.0, 2.0)[0][1] * 2.0
    with_ = sail_times_s(north, 0.0, 2.0, constant_current(0.5, 0.0))[0][1]
    against = sail_times_s(north, 0.0, 2.0, constant_current(0.5, 180.0))[0][1]
    across = sail_times_s(north, 100.0, 2.0, constant_current(0.5, 90.0), {1: 30.0})
    assert with_ == pytest.approx(length / 2.5, rel=1e-6) and against == pytest.approx(length / 1.5, rel=1e-6)
    assert across[0][1] - 100.0 == pytest.approx(length / math.sqrt(2.0**2 - 0.5**2), rel=1e-3)  # bearing ~0


def test_a_field_from_points_is_their_value_at_a_point_a_mean_between_and_refused_beyond_reach(tmp_path: Path) -> None:
    path = tmp_path / "c.csv"
    path.write_text("time,lat,lon,speed_mps,toward_deg\n"
                    "2026-12-21T00:00Z,47.00,-122.00,1.0,90\n2026-12-21T00:00Z,47.00,-121.99,1.0,270\n"
                    "2026-12-21T06:00Z,47.00,-122.00,0.0,0\n2026-12-21T06:00Z,47.00,-121.99,0.0,0\n")
    field = read_current(path)
    t0 = parse_time_s("2026-12-21T00:00Z")
    assert field.at(47.0, -122.0, t0) == pytest.approx((1.0, 0.0), abs=1e-9)
    e, _ = field.at(47.0, -121.995, t0)  # midway: the two cancel
    assert abs(e) < 1e-6
    assert field.at(47.0, -122.0, t0 + 3 * 3600.0)[0] == pytest.approx(0.5)  # halfway in time
    with pytest.raises(CurrentError, match="does not cover 47.10000, -122.00000: its nearest point is 11.1 km away"):
        field.at(47.1, -122.0, t0)
    with pytest.raises(CurrentError, match="covers 2026-12-21T00:00:00Z .. 2026-12-21T06:00:00Z"):
        field.at(47.0, -122.0, t0 + 7 * 3600.0)


@pytest.mark.parametrize(("text", "why"), [("lat,lon\n1,2\n", "needs the columns"),
                                           ("lat,lon,speed_mps,toward_deg\n1,2,fast,3\n", "line 2"),
                                           ("lat,lon,speed_mps,toward_deg\n1,2,-1,3\n", "line 2")])
def test_a_bad_current_file_is_named(tmp_path: Path, text: str, why: str) -> None:
    path = tmp_path / "c.csv"
    path.write_text(text)
    with pytest.raises(TideFileError, match=why):
        read_current(path)
    with pytest.raises(CurrentError, match="give SPEED_MPS@TOWARD_DEG"):
        parse_current("fast@north")
    assert parse_current("0.8@45").constant and np.isclose(parse_current("1@90").east_mps.flat[0], 1.0)
