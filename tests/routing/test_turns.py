"""Turn geometry: eq. (19) and the two cases of Figure 9, checked by hand and as properties."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from usvmission.routing.turns import critical_angle_rad, turn_at
from usvmission.vessel import VesselProfile


def test_critical_angle_eq19() -> None:
    """C_theta = 2 arctan(R_min / r_a)."""
    assert critical_angle_rad(10.0, 10.0) == pytest.approx(math.pi / 2)
    assert math.degrees(critical_angle_rad(20.0, 10.0)) == pytest.approx(126.8699, abs=1e-4)


def test_case_a_turning_inside_right_angle() -> None:
    """90 deg legs, r_a = 10, R_min = 5: inside, R = r_a tan(45) = 10, tangents 10 m from the corner."""
    v = VesselProfile(arrived_radius_m=10, min_turn_radius_m=5)
    t = turn_at(np.array([0.0, -100]), np.array([0.0, 0]), np.array([100.0, 0]), v)
    assert t is not None and t.case == "inside" and t.direction == "starboard"
    assert t.turn_radius_m == pytest.approx(10.0)
    assert t.entry_xy == pytest.approx((0.0, -10.0)) and t.exit_xy == pytest.approx((10.0, 0.0))
    assert t.centre_xy == pytest.approx((10.0, -10.0))
    assert t.leg_angle_deg == pytest.approx(90) and t.heading_change_deg == pytest.approx(90)


def test_case_b_turning_outside_sharp_turn() -> None:
    """30 deg between legs, r_a = 10, R_min = 20: outside, R = 20, tangents 20/tan(15 deg) from the corner."""
    v = VesselProfile(arrived_radius_m=10, min_turn_radius_m=20)
    b = np.array([0.0, 0.0])
    a = np.array([-500.0, 0.0])
    c = 500 * np.array([-math.cos(math.radians(30)), math.sin(math.radians(30))])
    t = turn_at(a, b, c, v)
    assert t is not None and t.case == "outside" and t.direction == "port"
    assert t.turn_radius_m == pytest.approx(20.0)
    assert t.tangent_length_m == pytest.approx(20 / math.tan(math.radians(15)))
    assert t.tangent_length_m > v.arrived_radius_m


@given(st.floats(5, 175), st.floats(1, 50), st.floats(1, 50), st.floats(0, 2 * math.pi))
def test_turn_properties(phi_deg: float, ra: float, rmin: float, heading: float) -> None:
    """Radius >= minimum, arc tangent to both legs at its ends, case as eq. (19) says."""
    v = VesselProfile(arrived_radius_m=ra, min_turn_radius_m=rmin)
    d_in = np.array([math.cos(heading), math.sin(heading)])
    delta = math.pi - math.radians(phi_deg)
    d_out = np.array([math.cos(heading + delta), math.sin(heading + delta)])
    b = np.array([3.0, 4.0])
    t = turn_at(b - 1e4 * d_in, b, b + 1e4 * d_out, v)
    assert t is not None and t.feasible
    assert t.turn_radius_m >= rmin - 1e-9
    assert (t.case == "inside") == (math.radians(phi_deg) >= critical_angle_rad(rmin, ra) - 1e-12)
    centre = np.array(t.centre_xy)
    for p, d in ((np.array(t.entry_xy), d_in), (np.array(t.exit_xy), d_out)):
        radius = p - centre
        assert float(np.hypot(*radius)) == pytest.approx(t.turn_radius_m, rel=1e-6)
        assert abs(float(radius @ d)) <= 1e-6 * t.turn_radius_m  # tangent
    arc = t.arc(0.1)
    sag = [abs(float(np.hypot(*(0.5 * (p + q) - centre))) - t.turn_radius_m) for p, q in zip(arc[:-1], arc[1:])]
    assert max(sag) <= 0.1 + 1e-9
