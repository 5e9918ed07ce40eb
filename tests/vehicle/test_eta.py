"""The live ETA: the way still to sail at the boat's own (smoothed) speed over the ground, holds added."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from usvmission.geo import geodesic_distance_m, metric_frame
from usvmission.mission.items import Mission, MissionItem, renumber, waypoint
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.vehicle.eta import EtaTracker, remaining_m
from usvmission.vehicle.watch import Current, Position

HOME = (21.83, 112.663)


def at(x: float, y: float) -> tuple[float, float]:
    lon, lat = metric_frame(HOME[1], HOME[0]).to_lonlat([x], [y])
    return float(lat[0]), float(lon[0])


def square(hold_s: float = 0.0) -> Mission:
    home = MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=round(HOME[0] * 1e7), y=round(HOME[1] * 1e7))
    wps = [waypoint(*at(x, y), hold_s, 5.0) for x, y in [(1000, 0), (1000, 1000), (0, 1000)]]
    return Mission(*HOME, renumber([home, *wps], MissionType.MISSION))


@given(st.floats(0, 1000), st.floats(0.5, 5.0), st.floats(0, 120))
def test_the_eta_is_the_way_left_over_the_speed_plus_the_holds(x: float, sog: float, hold: float) -> None:
    lines: list[str] = []
    eta = EtaTracker(square(hold), lines.append)
    eta(Current(1, 2), True)
    for _ in range(50):  # a steady speed: the smoothed speed is that speed
        eta(Position(0.0, *at(x, 0), sog), True)
    left = (1000 - x) + 1000 + 1000  # to the first corner, then two sides
    assert eta.eta_s == pytest.approx(left / sog + 3 * hold, rel=1e-3)
    assert lines[-1].startswith("ETA ") and "nmi at" in lines[-1]


def test_no_estimate_while_stopped_or_before_the_mission_runs_and_the_legs_follow_mission_current() -> None:
    lines: list[str] = []
    eta = EtaTracker(square(), lines.append)
    eta(Position(0.0, *at(0, 0), 2.0), False)  # not under way yet
    assert eta.eta_s is None and lines == []
    eta(Current(2, 2), True)
    eta(Position(0.0, *at(1000, 500), 0.1), True)
    assert eta.eta_s is None  # stopped
    dist, holds = remaining_m(square(), 3, *at(1000, 1000))
    assert dist == pytest.approx(geodesic_distance_m(*at(1000, 1000)[::-1], *at(0, 1000)[::-1])) and holds == 0
