"""A planned route against recorded traffic: pyais's real Aegean recording, and timed tracks made for the purpose."""

from __future__ import annotations

import json
from pathlib import Path

from usvmission.cli.main import main
from usvmission.geo import metric_frame
from usvmission.traffic.aivdm import read_ais_file
from usvmission.traffic.check import check_traffic
from usvmission.traffic.targets import PositionReport

AIS = Path(__file__).resolve().parents[1] / "data" / "ais"
HOME = (47.27, -122.45)


def at(dx_m: float, dy_m: float) -> tuple[float, float]:
    lon, lat = metric_frame(HOME[1], HOME[0]).to_lonlat([dx_m], [dy_m])
    return float(lat[0]), float(lon[0])


def gpx(path: Path, points: list[tuple[float, float]]) -> Path:
    pts = "".join(f'<rtept lat="{a}" lon="{o}"/>' for a, o in points)
    path.write_text(f'<?xml version="1.0"?><gpx version="1.1" creator="t" xmlns="http://www.topografix.com/GPX/1/1">'
                    f"<rte><name>r</name>{pts}</rte></gpx>")
    return path


def test_a_route_across_the_fast_ferry_lane_off_piraeus_finds_the_crossing(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """MMSI 237836700 was recorded at 28 knots on 247 degrees near 37.31 N 23.31 E; a route across it crosses its lane."""
    route = gpx(tmp_path / "aegean.gpx", [(37.36, 23.27), (37.26, 23.33)])
    assert main(["check", str(route), "--ais", str(AIS / "nmea_data_sample.txt"), "--json"]) == 0
    ais = json.loads(capsys.readouterr().out)["ais"]
    assert ais["targets"] == 163 and not ais["timed"]
    (lane,) = ais["lane_crossings"]
    assert lane["ships"] == ["237836700"] and abs(lane["lat"] - 37.3095) < 0.002 and abs(lane["lon"] - 23.3003) < 0.002
    assert 240 < lane["courses_deg"][0] < 255
    assert any("no receiver times" in n for n in ais["notes"])
    far = gpx(tmp_path / "far.gpx", [(36.0, 21.0), (36.05, 21.05)])
    assert main(["check", str(far), "--ais", str(AIS / "nmea_data_sample.txt"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["ais"]["lane_crossings"] == []


def test_only_a_ship_there_at_the_same_time_is_an_encounter() -> None:
    """Our boat east along y = 0 at 2 m/s, at x = 1000 m at 500 s; ships crossing x = 1000 m northward at 5 m/s."""
    route, times = [at(0, 0), at(2000, 0)], [1e9, 1e9 + 1000.0]

    def ship(mmsi: int, over_at_s: float) -> list[PositionReport]:  # at (1000, 0) at over_at_s, reported every 10 s
        return [PositionReport(mmsi, t, *at(1000, 5.0 * (t - over_at_s)), 5.0, 0.0)
                for t in [over_at_s - 400 + 10 * k for k in range(80)]]

    same = ship(1, 1e9 + 500.0)
    later = ship(2, 1e9 + 500.0 + 3600.0)
    before = ship(3, 1e9 + 350.0)  # crosses 150 s before we get there: 300 m ahead of us
    rep = check_traffic(route, times, same + later + before, [], cpa_m=250.0, horizon_s=900.0)
    close = {e.mmsi: e for e in rep.close}
    assert set(close) == {1}
    assert close[1].cpa_m < 1.0 and abs(close[1].at_s - (1e9 + 500.0)) < 1.0
    near = {e.mmsi: e.cpa_m for e in rep.encounters}
    assert 250 < near[3] < 300  # the closed form: 300 m apart in x, closing as it climbs
    assert 2 not in near  # an hour later: its recorded track does not overlap the voyage's times
    (lane,) = rep.lanes  # all three tracks cross the route at one place: one lane, whatever the time
    assert set(lane.ships) == {"1", "2", "3"} and abs(lane.along_m - 1000) < 1


def test_the_recording_read_for_a_check_says_what_it_skipped() -> None:
    rec = read_ais_file(AIS / "nmea_data_sample.txt")
    route = [(37.36, 23.27), (37.26, 23.33)]
    rep = check_traffic(route, [0.0, 3600.0], rec.reports, rec.statics)
    assert rep.targets == 163 and rep.reports == len(rec.reports)
    assert all(e.cpa_m >= 0 for e in rep.encounters)
