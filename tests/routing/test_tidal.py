"""Routes judged at the tide they meet, on a real bank in Clarence Strait (US5AK3MM) with Point Harrington's tide."""

from __future__ import annotations

import functools
import math

import pytest

from tests.conftest import ROOT, shared_cell
from usvmission.charts.reader import read_chart
from usvmission.routing.tidal import (
    LEVEL_STEP_M,
    TidalJudge,
    leg_times_s,
    spans,
    tide_vessel,
)
from usvmission.tide.clock import chart_clock
from usvmission.tide.source import parse_time_s, read_tide
from usvmission.vessel import VesselProfile

# across a bank charted 0-1.8 m (DEPARE DRVAL1 0) between deeper water: 1.7 m needed (draft 1.2 + 0.5)
BANK = [(56.0656745, -132.4751549), (56.0650889, -132.4675566)]
VESSEL = VesselProfile(hazard_clearance_m=15.0)
HIGH, LOW = "2026-12-21T19:00Z", "2026-12-22T01:40Z"  # +5.2 m and -0.5 m on MLLW at Point Harrington


@functools.lru_cache(maxsize=1)
def _judge() -> TidalJudge:
    chart = read_chart([shared_cell("US5AK3MM.000")])
    clock = chart_clock(read_tide(ROOT / "charts" / "tides" / "point-harrington.json"), chart.cells)
    return TidalJudge(chart, VESSEL, BANK, clock)


def test_the_bank_is_refused_at_datum_sailed_at_high_water_and_refused_at_low_water() -> None:
    judge = _judge()
    assert judge.level(0.0).alarms  # as charted: it crosses the safety contour
    high = judge.judge(parse_time_s(HIGH))
    assert not high.check.alarms and high.legs[0].lowest_m > 4.5
    low = judge.judge(parse_time_s(LOW))
    assert [f.object_class for f in low.check.alarms] == ["DEPARE"]
    alarm = low.check.alarms[0]
    assert "at the tide then (-0.6 m on MLLW" in alarm.rule and alarm.attributes["tide_m"] == pytest.approx(-0.6)
    ukc, leg = low.least_ukc  # type: ignore[misc]
    assert leg.charted_m == 0.0 and ukc == pytest.approx(leg.lowest_m - VESSEL.draft_m)
    assert low.as_dict()["least_under_keel_m"]["ukc_m"] < 0 < high.as_dict()["least_under_keel_m"]["ukc_m"]


def test_safe_departures_all_have_more_water_than_every_refused_one() -> None:
    judge = _judge()
    t0 = parse_time_s("2026-12-21T12:00Z")
    found = judge.window(t0, t0 + 15 * 3600.0, 1200.0)
    water = {t: judge.leg_tides(t)[0].lowest_m for t, _ in found}
    safe = [water[t] for t, ok in found if ok]
    refused = [water[t] for t, ok in found if not ok]
    assert safe and refused and max(refused) < min(safe) + LEVEL_STEP_M  # monotone in the water, to a level step
    runs = spans(found)
    assert any(a <= parse_time_s(HIGH) <= b for a, b in runs)
    assert not any(a <= parse_time_s(LOW) <= b for a, b in runs)


def test_leg_times_follow_the_speed_and_the_holds() -> None:
    pts = [(0.0, 0.0), (0.0, 0.01), (0.01, 0.01)]
    times = leg_times_s(pts, 1000.0, 2.0, {1: 60.0})
    d1 = 0.01 * 111_319.49  # about a hundredth of a degree of the equator
    assert times[0] == pytest.approx((1000.0, 1000.0 + d1 / 2), rel=1e-3)
    assert times[1][0] == pytest.approx(times[0][1] + 60.0) and times[1][1] - times[1][0] == pytest.approx(
        0.01 * 110_574.0 / 2, rel=2e-3)


def test_the_vessel_gets_the_lowest_water_rounded_down_and_the_clearance_loss_rounded_up() -> None:
    clock = _judge().clock
    t0 = parse_time_s(HIGH)
    v = tide_vessel(VESSEL, clock, t0, t0 + 3600.0)
    low, _ = clock.lowest_m(t0, t0 + 3600.0)
    assert v.tide_m <= low < v.tide_m + LEVEL_STEP_M + 1e-9
    assert v.required_depth_m == pytest.approx(VESSEL.required_depth_m - v.tide_m)
    above = clock.highest_m(t0, t0 + 3600.0) - (clock.clearance_datum_m or math.nan)
    assert above - 1e-9 <= v.tide_above_clearance_datum_m < above + LEVEL_STEP_M  # high water above MHW here
    assert v.required_clearance_m == pytest.approx(VESSEL.required_clearance_m + v.tide_above_clearance_datum_m)
