"""``check``, ``window`` and ``route`` with a tide: exit codes, reports, and one-line refusals."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import ROOT, shared_cell
from usvmission.cli.main import main

TIDE = str(ROOT / "charts" / "tides" / "point-harrington.json")
A, B = (56.0656745, -132.4751549), (56.0650889, -132.4675566)  # across a bank charted 0-1.8 m
OPTS = ["--hazard-clearance-m", "15"]


def _gpx(path: Path) -> Path:
    path.write_text('<?xml version="1.0"?><gpx version="1.1" creator="t" xmlns="http://www.topografix.com/GPX/1/1">'
                    f'<rte><rtept lat="{A[0]}" lon="{A[1]}"/><rtept lat="{B[0]}" lon="{B[1]}"/></rte></gpx>')
    return path


def test_check_of_a_bank_exits_4_at_datum_and_low_water_and_0_at_high_water(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    route, cell = str(_gpx(tmp_path / "bank.gpx")), str(shared_cell("US5AK3MM.000"))
    assert main(["check", route, cell, *OPTS, "--json"]) == 4
    plain = json.loads(capsys.readouterr().out)
    assert plain["tide"]["station"] is None and "MLLW" in plain["tide"]["note"]
    assert main(["check", route, cell, *OPTS, "--tide", TIDE, "--depart", "2026-12-21T11:00-08:00", "--json"]) == 0
    high = json.loads(capsys.readouterr().out)["tide"]
    assert high["station"] == "Point Harrington" and high["depart"] == "2026-12-21T19:00:00Z"
    assert high["least_under_keel_m"]["ukc_m"] > 3
    assert main(["check", route, cell, *OPTS, "--tide", TIDE, "--depart", "2026-12-22T01:40Z"]) == 4
    out = capsys.readouterr().out
    assert "at the tide then (-0.6 m on MLLW" in out and "least under-keel clearance -1." in out


def test_window_gives_the_departures_the_tide_allows(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    route, cell = str(_gpx(tmp_path / "bank.gpx")), str(shared_cell("US5AK3MM.000"))
    assert main(["window", route, cell, *OPTS, "--tide", TIDE, "--from", "2026-12-21T16:00Z", "--to",
                 "2026-12-22T02:00Z", "--step-min", "30", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["departures"] == 21 and 0 < data["safe_departures"] < 21
    assert any(w["first"] <= "2026-12-21T19:00:00Z" <= w["last"] for w in data["windows"])
    assert main(["window", route, cell, *OPTS, "--tide", TIDE, "--from", "2026-12-22T01:00Z", "--to",
                 "2026-12-22T02:00Z"]) == 4  # low water only
    assert "no departure in the span" in capsys.readouterr().out


def test_route_crosses_the_bank_at_high_water_and_goes_round_it_otherwise(capsys: pytest.CaptureFixture[str]) -> None:
    cell = str(shared_cell("US5AK3MM.000"))
    where = ["--from", f"{A[0]},{A[1]}", "--to", f"{B[0]},{B[1]}", *OPTS, "--no-cache", "--json"]
    lengths = {}
    for label, tide in (("datum", []), ("high", ["--tide", TIDE, "--depart", "2026-12-21T19:00Z"]),
                        ("low", ["--tide", TIDE, "--depart", "2026-12-22T01:40Z"])):
        assert main(["route", cell, *where, *tide]) == 0
        data = json.loads(capsys.readouterr().out)
        lengths[label] = data["distance_nmi"]
        assert (data["tide"]["station"] is None) == (label == "datum")
    assert lengths["high"] < 0.9 * min(lengths["datum"], lengths["low"])


@pytest.mark.parametrize(("extra", "why"), [
    (["--tide", TIDE], "--tide needs --depart TIME"),
    (["--depart", "2026-12-21T19:00Z"], "--depart needs --tide FILE"),
    (["--tide", TIDE, "--depart", "2026-12-21T19:00"], "has no time zone"),
    (["--tide", TIDE, "--depart", "2190-01-01T00:00Z"], "outside 1900-2100"),
])
def test_tide_options_given_wrong_are_one_line_and_exit_1(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                          extra: list[str], why: str) -> None:
    route = str(_gpx(tmp_path / "bank.gpx"))
    assert main(["check", route, str(shared_cell("US5AK3MM.000")), *OPTS, *extra]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert why in err[-1] and "Traceback" not in "\n".join(err)


def test_a_tide_on_another_datum_than_the_charts_is_refused_and_nothing_is_written(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    series = tmp_path / "h.csv"
    series.write_text("time,height_m,datum\n2026-12-21T00:00Z,1.5,LAT\n2026-12-22T00:00Z,0.5,LAT\n")
    out = tmp_path / "out"
    assert main(["route", str(shared_cell("US5AK3MM.000")), "--from", f"{A[0]},{A[1]}", "--to", f"{B[0]},{B[1]}",
                 *OPTS, "--no-cache", "--tide", str(series), "--depart", "2026-12-21T06:00Z", "-o", str(out)]) == 1
    assert "heights above LAT, the chart's soundings are on MLLW" in capsys.readouterr().err
    assert not any(tmp_path.glob("out*"))


def test_a_current_file_that_does_not_reach_the_route_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from tests.conftest import DEMO_CHART

    far = tmp_path / "c.csv"
    far.write_text("lat,lon,speed_mps,toward_deg\n10.0,100.0,0.5,90\n")
    assert main(["route", str(DEMO_CHART), "--from", "21.83,112.663", "--to", "21.664787,112.753098", "--no-cache",
                 "--current", str(far)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert "CurrentError" in err[-1] and "does not cover 21.8" in err[-1] and "km away" in err[-1]
    assert main(["route", str(DEMO_CHART), "--from", "21.83,112.663", "--to", "21.664787,112.753098", "--no-cache",
                 "--current", "0.5@90", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["current"]["name"] == "0.5 m/s toward 90 deg" and data["duration_s"] != data["current"][
        "still_water_duration_s"] and len(data["eta_after_s"]) == data["waypoint_count"]



def _tagged(line: str, t_s: float) -> str:
    """An AIVDM line with a receiver time in its NMEA 4.10 tag block (``c:``), as receivers log it."""
    from functools import reduce

    body = f"c:{int(t_s)}"
    return f"\\{body}*{reduce(lambda a, ch: a ^ ord(ch), body, 0):02X}\\{line}"


def test_check_with_charts_and_a_timed_recording_names_the_ship_on_the_route_only_when_it_is_there(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A ship lying still on the paper route's first leg, reported every minute 10:00-13:00Z: close if the boat leaves at 10:00Z,
    not judged if it leaves at 14:00Z (beyond the 900 s a report is trusted)."""
    from tests.conftest import DEMO_CHART
    from usvmission.mission.files import read_mission_file
    from usvmission.tide.source import parse_time_s
    from usvmission.traffic.aivdm import encode_position, encode_static
    from usvmission.traffic.targets import PositionReport, StaticData

    plan = ROOT / "missions" / "paper" / "paper.plan"
    wps = read_mission_file(str(plan)).waypoints()
    mid = ((wps[0].lat_deg + wps[1].lat_deg) / 2, (wps[0].lon_deg + wps[1].lon_deg) / 2)
    t0 = parse_time_s("2026-12-21T10:00Z", "t")
    lines = [_tagged(ln, t0) for ln in encode_static(StaticData(412000002, "ANCHORED", 70, 60.0))]
    lines += [_tagged(ln, t0 + 60 * k) for k in range(180) for ln in encode_position(PositionReport(412000002, None, *mid,
                                                                                                   0.0, 0.0))]
    rec = tmp_path / "ais.nmea"
    rec.write_text("\n".join(lines) + "\n")
    assert main(["check", str(plan), str(DEMO_CHART), "--ais", str(rec), "--depart", "2026-12-21T10:00Z", "--json"]) == 0
    ais = json.loads(capsys.readouterr().out)["ais"]
    (close,) = ais["close"]
    assert close["target"] == "ANCHORED (412000002)" and close["cpa_m"] < 30 and ais["timed"]
    assert main(["check", str(plan), str(DEMO_CHART), "--ais", str(rec), "--depart", "2026-12-21T14:00Z"]) == 0
    out = capsys.readouterr().out
    assert "0 ships within 463 m" in out and "no encounter can be judged" in out
