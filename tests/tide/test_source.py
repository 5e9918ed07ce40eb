"""Tide files: station JSON (neaps/tide-database) and CSV heights, and their one-line refusals."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import ROOT
from usvmission.errors import TideError, TideFileError
from usvmission.tide.source import (
    HeightSeries,
    TideStation,
    parse_time_s,
    read_tide,
)
from usvmission.units import iso_utc

TIDES = ROOT / "charts" / "tides"


def test_a_noaa_station_file_reads_with_its_constituents_and_datums() -> None:
    station = read_tide(TIDES / "tacoma-commencement-bay-sitcum-waterway.json")
    assert isinstance(station, TideStation) and station.station_id == "9446484"
    assert len(station.constituents) == 37 and station.constituents[0].name == "M2"
    assert station.licence == "public domain"
    assert station.msl_above_m("MLLW") == pytest.approx(2.274 - 0.189)


@pytest.mark.parametrize(("text", "why"), [
    ("not json", "is not JSON"),
    ("[1, 2]", "is not a tide station"),
    ('{"name": "sub", "type": "subordinate", "offsets": {"reference": "us-ak-ketchikan"}}',
     "subordinate station of 'us-ak-ketchikan'"),
    ('{"name": "bad", "type": "reference", "latitude": 1, "longitude": 2, "harmonic_constituents": '
     '[{"name": "M2", "amplitude": "big", "speed": 28.98, "phase_UTC": 1}]}', "M2 amplitude is 'big'"),
])
def test_a_bad_station_file_is_one_line_naming_the_cause(tmp_path: Path, text: str, why: str) -> None:
    path = tmp_path / "station.json"
    path.write_text(text)
    with pytest.raises(TideFileError, match=why) as info:
        read_tide(path)
    assert "\n" not in str(info.value)


def test_a_csv_of_heights_reads_and_its_faults_are_named(tmp_path: Path) -> None:
    path = tmp_path / "h.csv"
    path.write_text("time,height_m,datum\n2026-12-21T00:00Z,1.5,MLLW\n2026-12-21T01:00+01:00,1.0,MLLW\n"
                    "2026-12-21T02:00Z,0.5,MLLW\n")
    with pytest.raises(TideFileError, match="times must increase"):  # 01:00+01:00 is 00:00 UTC
        read_tide(path)
    path.write_text("time,height_m,datum\n2026-12-21T00:00Z,1.5,MLLW\n2026-12-21T01:00Z,1.0,MLLW\n")
    series = read_tide(path)
    assert isinstance(series, HeightSeries) and series.datum == "MLLW" and list(series.heights_m) == [1.5, 1.0]
    for body, why in (("time,height\n", "needs the columns"), ("time,height_m,datum\nyesterday,1,MLLW\nx,2,MLLW\n",
                                                                "line 2: time 'yesterday'"),
                      ("time,height_m,datum\n2026-12-21T00:00Z,1,MLLW\n2026-12-21T01:00Z,2,LAT\n", "mixes datums")):
        path.write_text(body)
        with pytest.raises(TideFileError, match=why):
            read_tide(path)


def test_a_time_needs_its_zone_and_round_trips() -> None:
    with pytest.raises(TideError, match="has no time zone"):
        parse_time_s("2026-12-21T14:30")
    t = parse_time_s("2026-12-21T06:30-08:00")
    assert iso_utc(t) == "2026-12-21T14:30:00Z"
    with pytest.raises(TideError, match="not an ISO 8601 time"):
        parse_time_s("noon")


def test_a_missing_tide_file_is_named(tmp_path: Path) -> None:
    with pytest.raises(TideFileError, match="cannot read tide file"):
        read_tide(tmp_path / "none.json")
    assert json.loads((TIDES / "point-harrington.json").read_text())["source"]["id"] == "9451005"
