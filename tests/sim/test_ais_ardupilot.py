"""
AIS through the bridge while the real ArduPilot Rover 4.6.2 SITL sails: a ship scripted to cross the boat's course,
its sentences encoded by pyais and sent to the bridge's AIS port as a receiver sends them. Every GCS must be warned
before the time of the CPA, and the sentences must reach the chart plotter's NMEA port as they came.
"""

from __future__ import annotations

import math
import socket
import threading
import time
from pathlib import Path

import pytest

from tests.conftest import ardurover, sitl_instance
from tests.vehicle.test_router import FakeQgc, wait_for

pytestmark = [pytest.mark.sitl, pytest.mark.ardupilot]

HOME = (21.83, 112.663)
CPA_IN_S = 60.0  # the ship is scripted to meet the boat's dead-reckoned position this long after it is first sent
SHIP_MPS = 5.0


def test_a_crossing_ship_is_warned_to_every_gcs_before_its_cpa(tmp_path: Path) -> None:
    ardurover()
    from usvmission.geo import metric_frame
    from usvmission.mission.routepoints import RoutePoint, mission_from_points
    from usvmission.sim import ardupilot
    from usvmission.sim.demo import free_udp_port
    from usvmission.traffic.aivdm import AivdmDecoder, encode_position, encode_static
    from usvmission.traffic.feed import AisFeed
    from usvmission.traffic.live import AisWatch
    from usvmission.traffic.targets import PositionReport, StaticData
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import StartCheck, start_mission
    from usvmission.vehicle.router import Router
    from usvmission.vehicle.transfer import upload_and_verify

    frame = metric_frame(HOME[1], HOME[0])
    lon, lat = frame.to_lonlat([0.0, 750.0, 1500.0], [0.0, 0.0, 0.0])
    mission = mission_from_points([RoutePoint(float(a), float(o)) for a, o in zip(lat, lon)], cruise_speed_mps=2.5)
    sim = ardupilot.start(*HOME, speedup=1, instance=sitl_instance(), workdir=tmp_path)
    qgc = FakeQgc()
    ais_port, nmea_port, local = free_udp_port(), free_udp_port(), free_udp_port()
    plotter = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    plotter.bind(("127.0.0.1", nmea_port))
    plotter.settimeout(0.2)
    forwarded: list[str] = []

    def listen() -> None:  # as OpenCPN does: all along (a socket left unread drops what overflows it)
        while plotter.fileno() >= 0:
            try:
                forwarded.extend(plotter.recv(4096).decode().split("\r\n"))
            except (TimeoutError, socket.timeout):
                continue
            except OSError:
                return

    threading.Thread(target=listen, daemon=True).start()
    notes: list[str] = []
    router = Router(sim.url, [f"udpout:127.0.0.1:{qgc.port}"], f"udpin:127.0.0.1:{local}", notify=notes.append,
                    nmea_out=f"udpout:127.0.0.1:{nmea_port}", ais=AisWatch(AivdmDecoder().feed, 300.0, 600.0),
                    ais_feed=AisFeed(f"udp:127.0.0.1:{ais_port}"))
    stop = threading.Event()
    thread = threading.Thread(target=router.run, args=(stop.is_set,), daemon=True)
    thread.start()
    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{local}") as link:
            link.connect(timeout_s=30)
            link.wait_ready(90)
            assert upload_and_verify(link.port(), mission, fence=False, rally=False, readiness=link).verified
            start_mission(link, ready_timeout_s=90, check=StartCheck(1e6, None, mission))

        def moving() -> bool:
            pos = qgc.of("GLOBAL_POSITION_INT", 1)
            return bool(pos) and math.hypot(pos[-1].vx, pos[-1].vy) > 150  # cm/s
        assert wait_for(moving, 60), "the boat never got under way"
        pos = qgc.of("GLOBAL_POSITION_INT", 1)[-1]
        x, y = frame.to_xy([pos.lon / 1e7], [pos.lat / 1e7])
        meet = (float(x[0]) + pos.vy / 100.0 * CPA_IN_S, float(y[0]) + pos.vx / 100.0 * CPA_IN_S)  # vy east, vx north
        t0 = time.monotonic()
        sent: list[str] = []
        warned_at = None
        for line in encode_static(StaticData(412000001, "CROSSER", 70, 80.0)):
            receiver.sendto(line.encode() + b"\r\n", ("127.0.0.1", ais_port))
            sent.append(line)
        while time.monotonic() - t0 < CPA_IN_S:
            t = time.monotonic() - t0
            slon, slat = frame.to_lonlat([meet[0]], [meet[1] - SHIP_MPS * (CPA_IN_S - t)])  # northward, on time
            for line in encode_position(PositionReport(412000001, None, float(slat[0]), float(slon[0]), SHIP_MPS, 0.0)):
                receiver.sendto(line.encode() + b"\r\n", ("127.0.0.1", ais_port))
                sent.append(line)
            if wait_for(lambda: any(str(m.text).startswith("AIS ") for m in qgc.of("STATUSTEXT", 1)), 2.0):
                warned_at = time.monotonic() - t0
                break
        time.sleep(0.5)
    finally:
        stop.set()
        thread.join(timeout=5)
        router.close()
        qgc.close()
        plotter.close()
        receiver.close()
        sim.stop()
    assert warned_at is not None, notes
    assert warned_at < CPA_IN_S
    text = next(str(m.text) for m in qgc.of("STATUSTEXT", 1) if str(m.text).startswith("AIS "))
    assert text.startswith("AIS CROSSER CPA")
    cpa = float(text.split("CPA ")[1].split("m")[0])
    assert cpa < 300
    aivdm = [f for f in forwarded if f.startswith("!AIVDM")]
    assert aivdm and set(aivdm) <= set(sent)
    print(f"\nwarned {warned_at:.1f} s after the first report, {CPA_IN_S - warned_at:.0f} s before the CPA: {text!r}")
