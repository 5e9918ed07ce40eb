"""NMEA 0183 for OpenCPN: sentences pynmea2 reads with valid checksums, and the bridge's feed against the boat."""

from __future__ import annotations

import math
import socket
import threading
import time
from types import SimpleNamespace

import pynmea2
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tests.simboat import start_boat
from usvmission.sim.demo import free_udp_port
from usvmission.vehicle.nmea import MAX_SENTENCE, NmeaFeed, checksum


def degrees(field: str, hemisphere: str) -> float:
    """``ddmm.mmmmm`` / ``dddmm.mmmmm`` and N/S/E/W to signed degrees, read from the sentence's own fields."""
    head, _, _ = field.partition(".")
    d = int(head[:-2])
    value = d + float(field[len(head) - 2:]) / 60.0
    return -value if hemisphere in "SW" else value


def msg(kind: str, **fields: float) -> SimpleNamespace:
    return SimpleNamespace(get_type=lambda: kind, **fields)


def position(lat: float, lon: float, vn: float = 0.0, ve: float = 0.0, hdg: int = 65535) -> SimpleNamespace:
    return msg("GLOBAL_POSITION_INT", lat=round(lat * 1e7), lon=round(lon * 1e7), alt=1500, vx=round(vn * 100),
               vy=round(ve * 100), hdg=hdg)


@settings(max_examples=200, deadline=None)
@given(lat=st.floats(-89.999, 89.999), lon=st.floats(-179.999, 179.999), vn=st.floats(-5, 5), ve=st.floats(-5, 5))
def test_every_sentence_parses_with_its_position_hemisphere_and_checksum(lat: float, lon: float, vn: float, ve: float) -> None:
    assume(round(lat * 1e7) != 0 or round(lon * 1e7) != 0)  # 0, 0 is ArduPilot's "no fix yet"
    lat, lon = round(lat * 1e7) / 1e7, round(lon * 1e7) / 1e7  # what GLOBAL_POSITION_INT carries
    feed = NmeaFeed([("t1", lat, lon)])
    feed.update(position(lat, lon, vn, ve, hdg=12345))
    feed.update(msg("GPS_RAW_INT", fix_type=3, satellites_visible=10, eph=120))
    lines = feed.due(0.0)
    kinds = [ln[3:6] for ln in lines]
    assert kinds == ["RMC", "GGA", "VTG", "HDT", "WPL", "RTE"]
    for line in lines:
        assert line.endswith("\r\n") and len(line) <= MAX_SENTENCE
        body, _, given_sum = line[1:].strip().partition("*")
        assert checksum(body) == given_sum
        parsed = pynmea2.parse(line.strip(), check=True)
        if line[3:6] in ("RMC", "GGA", "WPL"):
            plat, plon = degrees(parsed.lat, parsed.lat_dir), degrees(parsed.lon, parsed.lon_dir)
            assert abs(plat - lat) < 2e-7 and abs(plon - lon) < 2e-7
            assert parsed.lat_dir == ("N" if lat >= 0 else "S") and parsed.lon_dir == ("E" if lon >= 0 else "W")
    rmc = pynmea2.parse(lines[0].strip())
    sog_kn = math.hypot(round(vn * 100) / 100, round(ve * 100) / 100) * 3600 / 1852
    assert abs(float(rmc.spd_over_grnd) - sog_kn) <= 0.05 + 1e-9
    assert abs(float(pynmea2.parse(lines[3].strip()).heading) - 123.45) < 0.06


def test_no_sentence_before_a_fix_and_at_most_the_rate() -> None:
    feed = NmeaFeed(rate_hz=2.0)
    feed.update(position(0.0, 0.0))  # ArduPilot's 0, 0 before the EKF has a fix
    assert feed.due(0.0) == []
    feed.update(position(21.83, 112.663))
    assert len(feed.due(0.0)) == 3 and feed.due(0.3) == [] and len(feed.due(0.5)) == 3


def test_a_long_route_splits_its_rte_across_sentences() -> None:
    feed = NmeaFeed([(f"TASK{k:03d}", 21.8 + k * 1e-3, 112.6) for k in range(40)])
    feed.update(position(21.83, 112.663))
    rte = [pynmea2.parse(ln.strip()) for ln in feed.due(0.0) if ln[3:6] == "RTE"]
    assert len(rte) > 1 and [int(r.sen_num) for r in rte] == list(range(1, len(rte) + 1))
    assert {int(r.num_in_seq) for r in rte} == {len(rte)}
    assert [w for r in rte for w in r.waypoint_list] == [f"TASK{k:03d}" for k in range(40)]


@pytest.mark.sitl
def test_bridge_nmea_follows_the_simulated_boat(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The bridge's --nmea-out against a flying boat: 1-2 Hz, positions within metres of the boat, the plan's route."""
    from usvmission.mission.formats.wpl import read_waypoints
    from usvmission.mission.mavenums import MissionType
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import StartCheck, start_mission
    from usvmission.vehicle.protocol import upload
    from usvmission.vehicle.router import Router

    wp = tmp_path / "short.waypoints"
    wp.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t21.83\t112.663\t0\t1\n"
                  "1\t0\t3\t16\t0\t0\t0\t0\t21.832\t112.663\t0\t1\n2\t0\t3\t16\t0\t0\t0\t0\t21.832\t112.666\t0\t1\n")
    vehicle, port = start_boat(speedup=5)
    plotter = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    plotter.bind(("127.0.0.1", 0))
    plotter.settimeout(0.2)
    local = free_udp_port()
    mission = read_waypoints(wp)
    router = Router(f"udpout:127.0.0.1:{port}", [], f"udpin:127.0.0.1:{local}",
                    nmea_out=f"udpout:127.0.0.1:{plotter.getsockname()[1]}",
                    nmea=NmeaFeed([(f"WP{it.seq}", it.lat_deg, it.lon_deg) for it in mission.waypoints()]))
    stop = threading.Event()
    thread = threading.Thread(target=router.run, args=(stop.is_set,), daemon=True)
    thread.start()
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{local}") as link:
            link.connect(timeout_s=10)
            link.wait_ready()
            upload(link.port(), mission.items, MissionType.MISSION)
            start_mission(link, check=StartCheck(expected=mission))
            got: list[tuple[float, pynmea2.NMEASentence, tuple[float, float]]] = []
            t0 = time.monotonic()
            while time.monotonic() - t0 < 6:
                try:
                    data = plotter.recv(4096).decode("ascii")
                except socket.timeout:
                    continue
                got.append((time.monotonic(), pynmea2.parse(data.strip(), check=True), vehicle.position_lonlat()))
    finally:
        stop.set()
        thread.join(timeout=5)
        router.close()
        vehicle.stop()
        plotter.close()
    rmc = [(t, s, boat) for t, s, boat in got if s.sentence_type == "RMC"]
    rate = (len(rmc) - 1) / (rmc[-1][0] - rmc[0][0])
    assert 0.8 <= rate <= 2.2, rate
    for _, s, (lon, lat) in rmc:
        assert s.status == "A"
        dist = math.hypot((s.latitude - lat) * 111_320, (s.longitude - lon) * 111_320 * math.cos(math.radians(lat)))
        assert dist < 15.0, dist  # the boat moved on since the telemetry the sentence came from
    assert any(float(s.spd_over_grnd) > 1.0 for _, s, _ in rmc)  # it is sailing
    kinds = {s.sentence_type for _, s, _ in got}
    assert {"RMC", "GGA", "VTG", "WPL", "RTE"} <= kinds
    from usvmission.sim.vehicle import SIM_EPH_CM, SIM_SATELLITES

    gga = [s for _, s, _ in got if s.sentence_type == "GGA"]  # the vehicle's own GPS_RAW_INT, not 0 and 99.9
    assert int(gga[-1].num_sats) == SIM_SATELLITES and float(gga[-1].horizontal_dil) == SIM_EPH_CM / 100.0
    route = [w for _, s, _ in got if s.sentence_type == "RTE" for w in s.waypoint_list]
    assert route[:2] == ["WP1", "WP2"]


def test_the_bridge_names_the_route_as_the_gpx_export_does(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """OpenCPN gets the WPL / RTE names the .gpx of the same mission has (task points by name, WP<k> else)."""
    import gpxpy

    from tests.conftest import ROOT
    from usvmission.cli.bridge import nmea_route
    from usvmission.cli.main import main

    plan = ROOT / "missions" / "paper" / "paper.plan"
    assert main(["export", str(plan), "--format", "gpx", "-o", str(tmp_path / "p.gpx")]) == 0
    gpx_names = [p.name for p in gpxpy.parse((tmp_path / "p.gpx").read_text()).routes[0].points]
    feed = NmeaFeed(nmea_route(str(plan)))
    wpl = [pynmea2.parse(s.strip(), check=True) for s in feed.route_sentences() if s[3:6] == "WPL"]
    rte = [w for s in feed.route_sentences() if s[3:6] == "RTE" for w in pynmea2.parse(s.strip()).waypoint_list]
    assert [s.waypoint_id for s in wpl] == gpx_names == rte
    assert gpx_names[:3] == ["home", "WP1", "WP2"]  # before, the bridge counted mission items: WP2 was the first
