"""Harmonic predictions (utide) against a closed form and against a second library (pyTMD)."""

from __future__ import annotations

import datetime as dt
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import ROOT
from usvmission.errors import TideError
from usvmission.tide.harmonic import predict_msl_m
from usvmission.tide.source import Constituent, TideStation, read_tide

TIDES = ROOT / "charts" / "tides"
STATIONS = ["tacoma-commencement-bay-sitcum-waterway.json", "annapolis-us-naval-academy.json", "point-harrington.json"]
# the two libraries define M1, S1 and M3 with other phase conventions (a half turn apart on S1 and M3, other
# satellite terms on M1) and MF with another nodal factor: on these four they differ by 1-3.5 cm (README, Tides)
CONVENTIONS_DIFFER = {"M1", "S1", "M3", "MF"}


@settings(max_examples=60, deadline=None)
@given(amplitude=st.floats(0.01, 5.0), phase=st.floats(0.0, 360.0), days=st.floats(0.0, 20 * 365.25),
       solar=st.sampled_from([("S2", 30.0), ("S4", 60.0), ("S6", 90.0)]))
def test_a_solar_constituent_is_a_cosine_of_the_hour_angle_less_its_greenwich_phase(
        amplitude: float, phase: float, days: float, solar: tuple[str, float]) -> None:
    # S2 and its overtides have no nodal modulation and V = 0 at 0 h UTC: h = A cos(speed * hours - g)
    name, speed = solar
    station = TideStation("closed form", "0", 45.0, 0.0, (Constituent(name, amplitude, phase, speed),), {"MSL": 0.0})
    t0 = dt.datetime(2010, 1, 1, tzinfo=dt.UTC).timestamp() + days * 86400.0
    t = t0 + np.arange(0.0, 86400.0, 1800.0)
    hours = (t - dt.datetime(2010, 1, 1, tzinfo=dt.UTC).timestamp()) / 3600.0
    expected = amplitude * np.cos(np.radians(speed * hours - phase))
    assert np.abs(predict_msl_m(station, t) - expected).max() <= 0.003 * amplitude * (speed / 30.0)


@pytest.mark.parametrize("name", STATIONS)
def test_the_prediction_agrees_with_pytmd_within_2_cm_over_a_week(name: str) -> None:
    constituents = pytest.importorskip("pyTMD.constituents")
    station = read_tide(TIDES / name)
    t0 = dt.datetime(2026, 12, 21, tzinfo=dt.UTC).timestamp()
    t = t0 + np.arange(0.0, 7 * 86400.0, 360.0)
    same = tuple(c for c in station.constituents if c.name not in CONVENTIONS_DIFFER)
    ours = predict_msl_m(TideStation(station.name, "", station.lat_deg, station.lon_deg, same, {}), t)
    ids = [{"LAM2": "lambda2", "RHO": "rho1"}.get(c.name, c.name.lower()) for c in same]
    mjd = (t - dt.datetime(1858, 11, 17, tzinfo=dt.UTC).timestamp()) / 86400.0
    pu, pf, g = constituents.arguments(mjd, ids, corrections="GOT")
    amp = np.array([c.amplitude_m for c in same])
    lag = np.radians([c.phase_deg for c in same])
    theirs = (pf * amp * np.cos(np.radians(g) + pu - lag)).sum(axis=1)
    assert np.abs(ours - theirs).max() < 0.02
    assert ours.max() - ours.min() > 0.3  # a real tide, not two zeros agreeing


def test_a_time_outside_1900_2100_is_refused_naming_the_span() -> None:
    station = read_tide(TIDES / STATIONS[0])
    with pytest.raises(TideError, match="outside 1900-2100"):
        predict_msl_m(station, np.array([dt.datetime(2150, 1, 1, tzinfo=dt.UTC).timestamp()]))


def test_a_constituent_utide_does_not_know_is_named() -> None:
    station = TideStation("odd", "0", 45.0, 0.0, (Constituent("X9", 0.1, 0.0, 7.123),), {"MSL": 0.0})
    with pytest.raises(TideError, match=r"constituent X9 \(7.123 deg/h\)"):
        predict_msl_m(station, np.array([0.0]))


@pytest.mark.parametrize("name", STATIONS)
def test_every_noaa_constituent_is_predicted_and_the_range_is_the_datums(name: str) -> None:
    station = read_tide(TIDES / name)
    t0 = dt.datetime(2026, 1, 1, tzinfo=dt.UTC).timestamp()
    h = predict_msl_m(station, t0 + np.arange(0.0, 366 * 86400.0, 1800.0)) + station.msl_above_m("MLLW")
    d = station.datums_m
    # over a year the water falls below MLLW and rises above MHHW (means of the lower lows and higher highs), and
    # its mean is MSL above MLLW within a few cm (the year's mean is not the epoch's)
    assert h.min() < 0 < d["MHHW"] - d["MLLW"] < h.max()
    assert abs(float(h.mean()) - (d["MSL"] - d["MLLW"])) < 0.05 and not math.isnan(float(h.mean()))
