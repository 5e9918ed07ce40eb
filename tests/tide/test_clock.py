"""The tide on the chart's datum: offsets from the station's datums, and refusals where datums do not match."""

from __future__ import annotations

import datetime as dt
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT
from usvmission.charts.chart import CellInfo
from usvmission.errors import TideDatumError, TideError
from usvmission.tide.clock import chart_clock, tide_clock
from usvmission.tide.harmonic import predict_msl_m
from usvmission.tide.source import read_tide

TIDES = ROOT / "charts" / "tides"
T0 = dt.datetime(2026, 12, 21, tzinfo=dt.UTC).timestamp()


def test_heights_on_two_datums_differ_by_the_datums_difference() -> None:
    station = read_tide(TIDES / "point-harrington.json")
    t = T0 + np.arange(0.0, 86400.0, 600.0)
    mllw = tide_clock(station, 12, 16)  # NOAA cells: soundings on MLLW, clearances on MHW
    lat = tide_clock(station, 23)  # a LAT chart
    assert np.allclose(mllw.heights_m(t) - lat.heights_m(t), station.datums_m["LAT"] - station.datums_m["MLLW"])
    assert np.allclose(mllw.heights_m(t), predict_msl_m(station, t) + 2.516)
    assert mllw.clearance_datum_m == pytest.approx(3.89 + 0.701)  # MHW above MLLW
    low, at = mllw.lowest_m(T0, T0 + 86400.0)
    assert low == pytest.approx(float(mllw.heights_m(np.array([at]))[0])) and low <= mllw.heights_m(t).min() + 1e-9


def test_a_chart_datum_the_station_does_not_give_is_refused_naming_both() -> None:
    station = read_tide(TIDES / "point-harrington.json")
    with pytest.raises(TideDatumError, match=r"MLWS \(mean low water springs\).*Point Harrington.*LAT"):
        tide_clock(station, 1)


def test_cells_without_a_datum_or_on_two_datums_are_refused() -> None:
    station = read_tide(TIDES / "tacoma-commencement-bay-sitcum-waterway.json")
    noaa = CellInfo("a", "S57", "US5WA22M", sounding_datum=12, vertical_datum=16)
    ukho = CellInfo("b", "S57", "GB5X01SW", sounding_datum=23, vertical_datum=17)
    with pytest.raises(TideDatumError, match="different datums.*US5WA22M: MLLW, GB5X01SW: LAT"):
        chart_clock(station, [noaa, ukho])
    with pytest.raises(TideDatumError, match="demo does not say its sounding datum"):
        chart_clock(station, [CellInfo("c", "GPKG", "demo")])
    assert chart_clock(station, [noaa]).datum == "MLLW"


def test_a_series_on_another_datum_or_outside_its_span_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "h.csv"
    path.write_text("time,height_m,datum\n2026-12-21T00:00Z,1.5,LAT\n2026-12-21T06:00Z,0.5,LAT\n")
    series = read_tide(path)
    with pytest.raises(TideDatumError, match="heights above LAT, the chart's soundings are on MLLW"):
        tide_clock(series, 12)
    clock = tide_clock(series, 23)
    assert clock.heights_m(np.array([T0 + 3 * 3600.0]))[0] == pytest.approx(1.0)
    with pytest.raises(TideError, match="covers 2026-12-21T00:00:00Z .. 2026-12-21T06:00:00Z"):
        clock.heights_m(np.array([T0 + 7 * 3600.0]))
