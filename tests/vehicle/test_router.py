"""
The bridge with the simulated boat behind it and two ground stations in front: a pymavlink client standing in
for QGroundControl and MAVSDK's MissionRaw (an independent GCS); usvmission on the bridge's local endpoint.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from typing import Any

import pytest

from tests.conftest import DEMO_CHART, ROOT
from tests.simboat import start_boat
from usvmission.errors import LinkTimeout
from usvmission.mission.export import mission_from_plan
from usvmission.mission.items import MissionParams
from usvmission.mission.mavenums import MissionType
from usvmission.planner import plan
from usvmission.sim.demo import free_udp_port
from usvmission.spec import load_spec
from usvmission.vehicle.link import GCS_SYSTEM, MavlinkLink
from usvmission.vehicle.protocol import TransferParams, upload
from usvmission.vehicle.router import Router
from usvmission.vehicle.transfer import upload_and_verify


class Bridge:
    """A Router running in a thread."""

    def __init__(self, vehicle_port: int, outs: list[str], **kw: Any) -> None:
        self.local_port = free_udp_port()
        self.notes: list[str] = []
        self.router = Router(f"udpout:127.0.0.1:{vehicle_port}", outs, f"udpin:127.0.0.1:{self.local_port}",
                             notify=self.notes.append, **kw)
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self.router.run, args=(self._stop.is_set,), daemon=True)
        self.thread.start()

    def stop(self) -> None:
        self._stop.set()
        self.thread.join(timeout=5)
        self.router.close()


class FakeQgc:
    """A pymavlink GCS listening where the bridge sends (as QGC listens on udp 14550), sysid 255."""

    def __init__(self, port: int | None = None) -> None:
        from pymavlink import mavutil

        self.port = port or free_udp_port()
        self.conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{self.port}", source_system=255, source_component=190)
        self.msgs: list[Any] = []
        self._stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        last = 0.0
        while not self._stop.is_set():
            m = self.conn.recv_match(blocking=True, timeout=0.1)
            if m is not None and m.get_type() != "BAD_DATA":
                self.msgs.append(m)
            if time.monotonic() - last > 1 and self.conn.last_address:
                last = time.monotonic()
                self.conn.mav.heartbeat_send(6, 8, 0, 0, 0)

    def of(self, kind: str, sysid: int | None = None) -> list[Any]:
        return [m for m in list(self.msgs) if m.get_type() == kind and (sysid is None or m.get_srcSystem() == sysid)]

    def close(self) -> None:
        self._stop.set()
        self.thread.join(timeout=3)
        self.conn.close()


def wait_for(cond, timeout_s: float = 10.0) -> bool:  # type: ignore[no-untyped-def]
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.05)
    return False


@pytest.fixture(scope="module")
def mission():  # type: ignore[no-untyped-def]
    return mission_from_plan(plan(load_spec(ROOT / "missions" / "paper.toml")), MissionParams())[0]


@pytest.fixture()
def setup() -> Iterator[tuple[Any, ...]]:
    from mavsdk import ComponentType, Configuration, Mavsdk
    from mavsdk.logging import log_subscribe
    from mavsdk.plugins.mission_raw import MissionRaw

    log_subscribe(lambda *a: True)
    vehicle, vport = start_boat()
    qgc = FakeQgc()
    mport = free_udp_port()
    bridge = Bridge(vport, [f"udpout:127.0.0.1:{qgc.port}", f"udpout:127.0.0.1:{mport}"])
    gcs = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
    gcs.add_any_connection(f"udpin://127.0.0.1:{mport}")
    system = gcs.first_autopilot(15.0)
    raw = MissionRaw(system) if system is not None else None
    try:
        yield vehicle, qgc, bridge, system, raw
    finally:
        for obj in (raw, system, gcs):
            if obj is not None:
                obj.destroy()
        bridge.stop()
        qgc.close()
        vehicle.stop()


def test_two_gcs_and_usvmission_share_one_link(setup, mission) -> None:  # type: ignore[no-untyped-def]
    vehicle, qgc, bridge, system, raw = setup
    assert system is not None, "MAVSDK saw no autopilot through the bridge"
    assert wait_for(lambda: qgc.of("HEARTBEAT", 1) and qgc.of("GLOBAL_POSITION_INT", 1)), "QGC stand-in saw no vehicle"
    with MavlinkLink(f"udpout:127.0.0.1:{bridge.local_port}") as link:
        link.connect(timeout_s=10)
        report = upload_and_verify(link.port(), mission, readiness=link)
    assert report.verified
    # the transfer was addressed to usvmission: the other GCS saw none of it, and was told the mission changed
    assert not qgc.of("MISSION_REQUEST") and not qgc.of("MISSION_ACK")
    assert wait_for(lambda: any(f"mission changed by GCS {GCS_SYSTEM}" in str(m.text) for m in qgc.of("STATUSTEXT", 1)))
    # MAVSDK, a GCS of its own, downloads the same mission through the bridge
    got = raw.download_mission()
    assert [(g.x, g.y, g.command) for g in got[1:]] == [(it.x, it.y, int(it.command)) for it in mission.items[1:]]
    routes = bridge.router.stats_line()
    assert "vehicle in" in routes and "usvmission in" in routes


def test_bridge_survives_a_missing_gcs_and_a_gcs_restart(mission) -> None:  # type: ignore[no-untyped-def]
    vehicle, vport = start_boat()
    qgc = FakeQgc()
    gone = free_udp_port()  # nobody listens there
    bridge = Bridge(vport, [f"udpout:127.0.0.1:{gone}", f"udpout:127.0.0.1:{qgc.port}"])
    try:
        assert wait_for(lambda: qgc.of("HEARTBEAT", 1))
        port = qgc.port
        qgc.close()  # QGC quits ...
        time.sleep(1.5)
        qgc = FakeQgc(port)  # ... and starts again on the same port
        assert wait_for(lambda: qgc.of("HEARTBEAT", 1)), "the restarted GCS hears the vehicle again"
        with MavlinkLink(f"udpout:127.0.0.1:{bridge.local_port}") as link:
            link.connect(timeout_s=10)
            assert upload_and_verify(link.port(), mission, readiness=link).verified
        assert bridge.thread.is_alive()
    finally:
        bridge.stop()
        qgc.close()
        vehicle.stop()


def test_signed_vehicle_through_the_bridge(mission) -> None:  # type: ignore[no-untyped-def]
    """Signed frames pass byte for byte: a signed GCS uploads through the bridge; an unsigned one is refused."""
    key = bytes(range(32))
    vehicle, vport = start_boat(signing_key=key)
    bridge = Bridge(vport, [])
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{bridge.local_port}") as link:
            link.connect(timeout_s=10)
            with pytest.raises(LinkTimeout):
                upload(link.port(), mission.items[:3], MissionType.MISSION, TransferParams(timeout_s=0.3, retries=2))
        with MavlinkLink(f"udpout:127.0.0.1:{bridge.local_port}", signing_key=key) as link:
            link.connect(timeout_s=10)
            assert upload_and_verify(link.port(), mission, fence=False, rally=False, readiness=link).verified
    finally:
        bridge.stop()
        vehicle.stop()


def test_live_safety_watch_warns_every_gcs(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """A boat driven across an island: every GCS gets a STATUSTEXT warning from the bridge, and it prints a line."""
    from usvmission.charts.reader import read_chart
    from usvmission.charts.watch import DangerWatch
    from usvmission.mission.formats.wpl import read_waypoints
    from usvmission.vehicle.operations import StartCheck, start_mission
    from usvmission.vessel import VesselProfile

    wp = tmp_path / "across.waypoints"
    wp.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t21.83\t112.663\t0\t1\n"
                  "1\t0\t3\t16\t0\t0\t0\t0\t21.71449\t112.573625\t0\t1\n")
    vehicle, vport = start_boat(speedup=2000)
    qgc = FakeQgc()
    watch = DangerWatch(read_chart(DEMO_CHART), VesselProfile(hazard_clearance_m=20)).short
    bridge = Bridge(vport, [f"udpout:127.0.0.1:{qgc.port}"], watch=watch)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{bridge.local_port}") as link:
            link.connect(timeout_s=10)
            link.wait_ready()
            upload(link.port(), read_waypoints(wp).items, MissionType.MISSION)
            start_mission(link, check=StartCheck(expected=read_waypoints(wp)))  # the boat is at its start
        assert wait_for(lambda: any("ON CHARTED LAND" in str(m.text) for m in qgc.of("STATUSTEXT", 1)), 30)
        assert any("usvmission: within" in n or "depth" in n for n in bridge.notes)
        assert all(len(n) <= 50 for n in bridge.notes if n.startswith("usvmission:"))
    finally:
        bridge.stop()
        qgc.close()
        vehicle.stop()


def test_serial_radio_that_drops_is_reopened(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """A serial link (a pseudo-terminal behind a device name) unplugged and plugged back: the bridge carries on."""
    import os

    from pymavlink.dialects.v20 import ardupilotmega as v20

    def plug() -> tuple[int, int]:
        master, slave = os.openpty()
        link = tmp_path / "radio"
        link.unlink(missing_ok=True)
        link.symlink_to(os.ttyname(slave))
        return master, slave

    enc = v20.MAVLink(None, srcSystem=1, srcComponent=1)

    def beats(master: int, n: int = 5) -> None:
        for _ in range(n):
            os.write(master, enc.heartbeat_encode(11, 3, 0, 0, 4).pack(enc))
            time.sleep(0.1)

    qgc = FakeQgc()
    master, slave = plug()
    notes: list[str] = []
    router = Router(f"{tmp_path / 'radio'},57600", [f"udpout:127.0.0.1:{qgc.port}"], None, notify=notes.append)
    stop = threading.Event()
    thread = threading.Thread(target=router.run, args=(stop.is_set,), daemon=True)
    thread.start()
    try:
        beats(master)
        assert wait_for(lambda: qgc.of("HEARTBEAT", 1))
        os.close(master)
        os.close(slave)
        assert wait_for(lambda: any("lost" in n and "reopening" in n for n in notes))
        seen = len(qgc.of("HEARTBEAT", 1))
        master, slave = plug()  # the radio comes back under the same name
        assert wait_for(lambda: router.vehicle.stats.reopens >= 1, 10)
        beats(master)
        assert wait_for(lambda: len(qgc.of("HEARTBEAT", 1)) > seen), "frames flow again after the reopen"
        assert thread.is_alive()
    finally:
        stop.set()
        thread.join(timeout=5)
        router.close()
        qgc.close()
        for fd in (master, slave):
            try:
                os.close(fd)
            except OSError:
                pass


def test_a_stream_joined_mid_frame_counts_no_bad_frames_but_later_garbage_does() -> None:
    """Issue 30: the bridge counted 24 bad frames at start-up: the tail of a frame it joined mid-way. Bytes before
    an endpoint's first good frame are not errors; garbage between good frames still is."""
    from pymavlink.dialects.v20 import ardupilotmega as v20

    from usvmission.vehicle.router import Endpoint

    mav = v20.MAVLink(None, srcSystem=1, srcComponent=1)
    frame = bytes(mav.heartbeat_encode(11, 3, 0, 0, 4).pack(mav))
    chunks = [frame[7:], frame * 3, frame[:6] + b"\x13\x37garbage" + frame]

    class Conn:
        def recv(self) -> bytes:
            return chunks.pop(0) if chunks else b""

    parser = v20.MAVLink(None)
    parser.robust_parsing = True
    ep = Endpoint("vehicle", "udpin:127.0.0.1:1", conn=Conn(), parser=parser)
    ep.read()
    assert ep.stats.parse_errors == 0 and ep.stats.frames_in == 0
    assert len(ep.read()) == 3 and ep.stats.parse_errors == 0
    ep.read()
    assert ep.stats.parse_errors > 0


def test_the_bridge_watch_ignores_the_position_before_a_fix() -> None:
    """Issue 30: at boot ArduPilot reports 0, 0 until its GPS has a fix; the bridge warned "outside chart coverage"
    from it. A 0, 0 position is not judged; the first real one is."""
    from types import SimpleNamespace

    seen: list[tuple[float, float]] = []

    def watch(lat: float, lon: float) -> str | None:
        seen.append((lat, lon))
        return None

    from usvmission.vehicle.router import Router

    bridge = Router("udpin:127.0.0.1:0", [], local_url=None, watch=watch)

    def position(lat: int, lon: int) -> SimpleNamespace:
        return SimpleNamespace(get_type=lambda: "GLOBAL_POSITION_INT", lat=lat, lon=lon)

    bridge._from_vehicle(position(0, 0), 0)
    assert seen == []
    bridge._from_vehicle(position(218300000, 1126630000), 0)
    assert seen == [(21.83, 112.663)]


def test_two_boats_on_one_link_are_each_served_and_watched_under_their_own_sysid(mission) -> None:  # type: ignore[no-untyped-def]
    """
    Issue 33: two simulated boats (SYSID_THISMAV 1 and 2) send to one UDP port of the bridge, as through one
    multipoint radio. A GCS sees both; usvmission uploads to boat 2 alone by --sysid; each boat's watch speaks under
    its own system id, with its id in front; the mission-changed notice names boat 2.
    """
    from usvmission.sim.vehicle import SimConfig, SimVehicle
    from usvmission.vehicle.router import BRIDGE_COMPONENT

    radio = free_udp_port()
    boats = [SimVehicle(SimConfig(21.83, 112.663 + 0.002 * k, connect=f"udpout:127.0.0.1:{radio}", sysid=k + 1)).start()
             for k in range(2)]
    qgc = FakeQgc()
    local = free_udp_port()
    notes: list[str] = []
    router = Router(f"udpin:127.0.0.1:{radio}", [f"udpout:127.0.0.1:{qgc.port}"], f"udpin:127.0.0.1:{local}",
                    notify=notes.append, watches={2: lambda lat, lon: "off its corridor"})
    stop = threading.Event()
    thread = threading.Thread(target=router.run, args=(stop.is_set,), daemon=True)
    thread.start()
    try:
        assert wait_for(lambda: {1, 2} <= {m.get_srcSystem() for m in qgc.of("HEARTBEAT")}, 10)
        with MavlinkLink(f"udpout:127.0.0.1:{local}") as link:
            link.connect(timeout_s=10, system=2)
            assert link.vehicle is not None and link.vehicle.system == 2
            assert upload_and_verify(link.port(), mission, fence=False, rally=False, readiness=link).verified
        assert len(boats[1].stored[MissionType.MISSION]) == len(mission.items)
        assert len(boats[0].stored[MissionType.MISSION]) == 1  # boat 1 holds only its home
        assert set(router.watched) == {1, 2}
        texts = lambda sysid: [m.text for m in qgc.of("STATUSTEXT", sysid)  # noqa: E731
                               if m.get_srcComponent() == BRIDGE_COMPONENT]
        assert wait_for(lambda: "2: off its corridor" in texts(2), 5)
        assert wait_for(lambda: any("mission changed by GCS" in t for t in texts(2)), 5)
        assert not any("corridor" in t or "changed" in t for t in texts(1))
    finally:
        stop.set()
        thread.join(timeout=5)
        router.close()
        qgc.close()
        for boat in boats:
            boat.stop()
