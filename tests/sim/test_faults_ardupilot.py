"""
Faults against the real autopilot (ArduPilot Rover 4.6.2 SITL, ../shared/sitl), as a user meets them on the
command line (issue 30): the vehicle process killed mid-upload, and a forced reboot mid-mission while `monitor`
watches over TCP. Each ends in one line and exit 1; the monitor reconnects, says the reboot once, and keeps the
track it had.
"""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import pytest

from tests.conftest import ROOT, ardurover, sitl_instance
from usvmission.errors import LinkError

pytestmark = [pytest.mark.sitl, pytest.mark.ardupilot]
HOME = (21.83, 112.663)
#: The force code of MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN's param6: reboot even while armed (ArduPilot GCS_Common).
FORCE_REBOOT = 20190226


def usvmission(*args: str) -> subprocess.Popen:  # type: ignore[type-arg]
    return subprocess.Popen([sys.executable, "-m", "usvmission", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def big_plan(path: Path, n: int = 654) -> Path:
    """A mission of n waypoints and home (655 items: Rover's limit) in open water off the paper's start."""
    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.items import Mission, renumber, waypoint
    from usvmission.mission.mavenums import MissionType

    pts = [waypoint(HOME[0] - 0.0001 * (k % 50), HOME[1] + 0.0001 * (k // 50), 0.0, 5.0) for k in range(n)]
    items = renumber([waypoint(*HOME, 0.0, 5.0), *pts], MissionType.MISSION)
    write_plan(Mission(*HOME, items, (), ()), path)
    return path


def _open_when_listening(url: str, within_s: float = 30.0):  # type: ignore[no-untyped-def]
    """A link to a SITL port that opens its listener only once the simulation runs: tried until it accepts."""
    from usvmission.vehicle.link import MavlinkLink

    end = time.monotonic() + within_s
    while True:
        try:
            return MavlinkLink(url)
        except LinkError:
            if time.monotonic() > end:
                raise
            time.sleep(0.5)


def start_with_udp_serial1(home: tuple[float, float], speedup: float, workdir: Path) -> tuple[Any, str]:
    """
    A SITL whose SERIAL1 sends UDP to a port of ours (as a telemetry radio's bridge does), and the ``udpin:`` URL a
    second ground station listens on there. Over TCP the SITL twice stopped serving SERIAL1 (a link opened early and
    left unread for a minute, then fresh SERIAL1 and SERIAL2 links too): UDP has no connection to stall.
    """
    from usvmission.sim import ardupilot
    from usvmission.sim.demo import free_udp_port

    port = free_udp_port()
    sim = ardupilot.start(*home, speedup=speedup, instance=sitl_instance(), workdir=workdir,
                          serial1=f"udpclient:127.0.0.1:{port}")
    return sim, f"udpin:127.0.0.1:{port}"


def _boot_ms(link: Any, within_s: float) -> int | None:
    """The vehicle's time since boot (GLOBAL_POSITION_INT.time_boot_ms) heard within ``within_s``, or None."""
    end = time.monotonic() + within_s
    while time.monotonic() < end:
        try:
            msg = link.recv({"GLOBAL_POSITION_INT"}, min(1.0, end - time.monotonic()))
        except LinkError:
            return None
        if msg is not None:
            return int(msg.time_boot_ms)
    return None


def _rebooted_since(link: Any, boot_ms: int, within_s: float) -> bool:
    """Whether the vehicle's clock since boot went back (it restarted) within ``within_s``: below the latest time
    heard, from ``boot_ms`` on, not only below ``boot_ms`` (at a speed-up the new clock soon passes an old one)."""
    end = time.monotonic() + within_s
    latest = boot_ms
    while time.monotonic() < end:
        now = _boot_ms(link, end - time.monotonic())
        if now is not None and now < latest:
            return True
        latest = max(latest, now or 0)
    return False


def drain(link: Any) -> int:
    """Drop every datagram (or byte) waiting in the link's socket and every message parsed from it and not yet
    read: the next message read is one the vehicle sends from now on. Returns how many were dropped."""
    sock = link.conn.port
    dropped = 0
    while True:
        try:
            if not sock.recv(65536, socket.MSG_DONTWAIT):
                break
        except OSError:  # nothing waits (EAGAIN), or a refusal the socket reported
            break
        dropped += 1
    while link.conn.recv_match(blocking=False) is not None:
        dropped += 1
    return dropped


def force_reboot(sim, first):  # type: ignore[no-untyped-def]
    """
    MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN with the force code from a second ground station: over ``first`` (the UDP
    SERIAL1 link of :func:`start_with_udp_serial1`), else over a fresh TCP link on SERIAL2. Returns (the command's
    result, the link used, to close).

    Sent once a link, never re-sent on a lost COMMAND_ACK: a vehicle that rebooted before its ACK got out would
    take the re-sent command after its boot and reboot twice (a CI rehearsal under load: the monitor lost its link
    twice). A missing ACK counts as ACCEPTED when the vehicle's clock since boot went back.

    What waits unread in the link's socket is dropped first: ``first``, left unread through the upload and the
    start, held a full socket of old messages, so the ACK that came was dropped, and the clock "before" read from
    that backlog was so old that the rebooted vehicle's clock (at the speed-up) had passed it again by the time it
    was read (two CI rehearsals under the fleet flight's load failed so). Opening the link afresh instead failed
    too: no heartbeat came on the new socket in 30 s (a CI rehearsal; the SITL's UDP client, refused while no
    socket listened, likely stopped sending).
    """
    from usvmission.mission.mavenums import MavCmd, MavResult

    link = first
    for port in (None, 3):
        try:
            if port is not None:
                if link is not None:
                    link.close()
                link = _open_when_listening(f"tcp:127.0.0.1:{sim.port + port}")
                link.connect(timeout_s=20)
            drain(link)
            before = _boot_ms(link, 10.0)
            try:
                # 15 s for the ACK: a CI rehearsal under the fleet flight's load heard none in 5 s on either link
                result, _ = link.command(MavCmd.PREFLIGHT_REBOOT_SHUTDOWN, 1, 0, 0, 0, 0, FORCE_REBOOT,
                                         timeout_s=15.0, retries=0)
                return result, link
            except LinkError:
                if before is not None and _rebooted_since(link, before, 40.0):
                    return MavResult.ACCEPTED, link
        except LinkError:
            continue
    return None, link


class CountingTap:
    """
    A TCP pass-through between a ground station and the SITL's SERIAL0 that counts the MISSION_REQUEST_INT the
    vehicle sends: the test kills the vehicle a number of items into the upload, whenever that comes (a fixed sleep
    fell before the upload began when the command's start took seconds under load).
    """

    def __init__(self, vehicle_port: int) -> None:
        import socket
        import threading

        from pymavlink.dialects.v20 import ardupilotmega as mavlink

        self.vehicle_port = vehicle_port
        self.requests = 0
        self._parser = mavlink.MAVLink(None)
        self._parser.robust_parsing = True  # the SITL says a text line before MAVLink on a new connection
        self._server = socket.create_server(("127.0.0.1", 0))
        self.url = f"tcp:127.0.0.1:{self._server.getsockname()[1]}"
        self._sockets: list[Any] = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        import socket
        import threading

        try:
            client, _ = self._server.accept()
        except OSError:
            return
        vehicle = socket.create_connection(("127.0.0.1", self.vehicle_port))
        self._sockets += [client, vehicle]
        threading.Thread(target=self._pump, args=(client, vehicle, False), daemon=True).start()
        self._pump(vehicle, client, True)

    def _pump(self, src: Any, dst: Any, count: bool) -> None:
        import socket

        while True:
            try:
                data = src.recv(65536)
            except OSError:
                data = b""
            if not data:
                for sock in (dst, src):
                    try:
                        sock.shutdown(socket.SHUT_RDWR)
                    except OSError:
                        pass
                return
            if count:
                for msg in self._parser.parse_buffer(data) or []:
                    if msg.get_type() in ("MISSION_REQUEST", "MISSION_REQUEST_INT"):  # Rover 4.6.2: 40 only
                        self.requests += 1
            try:
                dst.sendall(data)
            except OSError:
                return

    def close(self) -> None:
        for sock in [self._server, *self._sockets]:
            sock.close()


def test_the_vehicle_killed_mid_upload_ends_in_one_line(tmp_path: Path) -> None:
    """SIGKILL of the SITL during a 655-item upload over TCP (at real speed it takes ~28 s), once the vehicle has
    asked for 100 items: one line naming what was sent and what the vehicle holds now, exit 1, no traceback (it was
    ConnectionResetError through protocol.py)."""
    ardurover()
    from usvmission.sim import ardupilot

    sim = ardupilot.start(*HOME, speedup=1, instance=sitl_instance(), workdir=Path(tempfile.mkdtemp()))
    tap = CountingTap(sim.port)
    try:
        proc = usvmission("upload", "--connect", tap.url, str(big_plan(tmp_path / "big.plan")))
        end = time.monotonic() + 120
        while tap.requests < 100 and time.monotonic() < end and proc.poll() is None:
            time.sleep(0.05)
        assert tap.requests >= 100, (tap.requests, proc.poll())
        sim.process.send_signal(signal.SIGKILL)
        out, err = proc.communicate(timeout=60)
    finally:
        tap.close()
        sim.stop()
    assert proc.returncode == 1, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"error: LinkLost: the link to {tap.url} was lost during the mission upload, after ")
    assert "of 655 items were sent (its stored mission is now partial" in lines[0]


def test_a_reboot_mid_mission_is_said_once_and_monitor_reconnects(tmp_path: Path) -> None:
    """
    A forced MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN mid-mission while `monitor --until-complete` watches over TCP (it
    printed "EOF on TCP socket" ~900,000 times and never reconnected): monitor reconnects, says once that the
    vehicle rebooted at item k of n, sees it come back disarmed, ends with one line and exit 1, and the track it
    wrote as it went holds the positions from before the reboot.
    """
    ardurover()
    from usvmission.mission.mavenums import MavResult
    from usvmission.vehicle.link import MavlinkLink

    sim, serial1 = start_with_udp_serial1(HOME, 20, Path(tempfile.mkdtemp()))
    plan = ROOT / "missions" / "paper" / "paper.plan"
    track = tmp_path / "track.geojson"
    def run(*step: str) -> subprocess.CompletedProcess:  # type: ignore[type-arg]
        return subprocess.run([sys.executable, "-m", "usvmission", *step], cwd=ROOT, capture_output=True,
                              text=True, timeout=240)

    second: MavlinkLink | None = None  # a second ground station on SERIAL1: it forces the reboot later
    try:
        # FENCE_ENABLE 1 from the .param without the fence itself: the vehicle refuses to arm, and says why
        assert run("upload", "--connect", sim.url, str(plan), "--no-fence", "--set-params").returncode == 0
        second = MavlinkLink(serial1)  # SERIAL1 sends once the simulation runs (SERIAL0 had a client)
        second.connect(timeout_s=30)
        refused = run("start", "--connect", sim.url, "--plan", str(plan), "--ready-timeout-s", "40")
        assert refused.returncode == 1
        line = refused.stderr.strip().splitlines()[-1]
        assert line.startswith("error: VehicleRefused: vehicle refused arming") and "PreArm" in line, refused.stderr
        assert "Field Elevation" not in line
        with MavlinkLink(sim.url) as link:  # left as it was found: disarmed, not in AUTO
            link.connect(timeout_s=10)
            link.recv({"HEARTBEAT"}, 2.0)
            assert not link.state.base_mode & 128 and link.state.custom_mode != 10
        for step in (["upload", "--connect", sim.url, str(plan), "--set-params"],
                     ["start", "--connect", sim.url, "--plan", str(plan)]):
            done = run(*step)
            assert done.returncode == 0, done.stderr
        mon = usvmission("monitor", "--connect", sim.url, "--until-complete", "--track", str(track))
        end = time.monotonic() + 120  # until the track holds positions from before the reboot (8 s of sleep was a
        while time.monotonic() < end and mon.poll() is None:  # single point under a second test run's load)
            if track.exists() and len(json.loads(track.read_text())["features"][0]["geometry"]["coordinates"]) > 5:
                break
            time.sleep(0.2)
        result, second = force_reboot(sim, second)
        assert result == MavResult.ACCEPTED
        before = json.loads(track.read_text())["features"][0]["geometry"]["coordinates"]
        out, err = mon.communicate(timeout=120)
    finally:
        if second is not None:
            second.close()
        sim.stop()
    assert mon.returncode == 1, (out, err)
    assert "Traceback" not in err and "EOF on TCP socket" not in out + err
    lines = err.strip().splitlines()
    assert sum(line.startswith("warning: the link was lost") for line in lines) == 1, lines
    assert sum(line.startswith("warning: the vehicle rebooted (") for line in lines) == 1, lines  # said once
    assert lines[-1].startswith("error: MonitorError: the vehicle rebooted at item ")
    assert "the mission cannot go on by itself" in lines[-1]
    assert len(before) > 5
    assert len(json.loads(track.read_text())["features"][0]["geometry"]["coordinates"]) >= len(before)


def test_a_boat_held_at_its_fence_edge_is_named_as_such(tmp_path: Path) -> None:
    """
    Rover stops a boat at the edge of its fence (FENCE_ACTION never fires for a target outside it): the monitor
    used to call that "not progressing ... 951 m away". With the next waypoint outside the fence the vehicle holds,
    it names the fence and how far inside its edge the boat is.
    """
    ardurover()
    import numpy as np

    from usvmission.errors import MonitorError
    from usvmission.geo import metric_frame
    from usvmission.mission.export import fence_items
    from usvmission.mission.fence import Fences
    from usvmission.mission.items import Mission, renumber, waypoint
    from usvmission.mission.mavenums import MissionType
    from usvmission.sim import ardupilot
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import StartCheck, monitor_mission, start_mission
    from usvmission.vehicle.transfer import upload_and_verify
    from usvmission.vehicle.watch import Fault

    frame = metric_frame(HOME[1], HOME[0])
    box = np.array([(-150.0, -150.0), (150.0, -150.0), (150.0, 150.0), (-150.0, 150.0)])  # 150 m round home
    lon, lat = frame.to_lonlat(box[:, 0], box[:, 1])
    fence = fence_items(Fences((np.column_stack([lon, lat]),), ()))
    first_lon, first_lat = frame.to_lonlat(0.0, 80.0)  # inside the fence
    goal_lon, goal_lat = frame.to_lonlat(0.0, 400.0)  # 400 m north: 250 m outside the fence
    items = renumber([waypoint(*HOME, 0.0, 5.0), waypoint(float(first_lat), float(first_lon), 0.0, 5.0),
                      waypoint(float(goal_lat), float(goal_lon), 0.0, 5.0)], MissionType.MISSION)
    mission = Mission(*HOME, items, fence, ())
    sim = ardupilot.start(*HOME, speedup=20, instance=sitl_instance(), workdir=Path(tempfile.mkdtemp()))
    try:
        with MavlinkLink(sim.url) as link:
            link.connect(timeout_s=30)
            assert upload_and_verify(link.port(), mission, readiness=link).verified
            for name, value in (("FENCE_TYPE", 4.0), ("FENCE_ACTION", 2.0), ("FENCE_ENABLE", 1.0), ("WP_RADIUS", 5.0)):
                link.set_param(name, value)
            start_mission(link, check=StartCheck(expected=mission))
            with pytest.raises(MonitorError, match=r"held at the fence: it is \d+\.\d m inside the fence edge and its "
                                                   r"next waypoint \(item 2, \d+ m away\) is outside the fence") as info:
                monitor_mission(link, mission=mission, stall_s=30.0)
            assert info.value.fault == Fault.FENCE
    finally:
        sim.stop()


def test_a_vehicle_killed_mid_monitor_ends_after_the_reconnect_window_with_its_track(tmp_path: Path) -> None:
    """
    The SITL killed (SIGKILL) while `monitor` watches over TCP: the link is lost, re-opened for --reconnect-s, and
    when the vehicle does not come back, one line saying so, exit 1; the track holds the positions it had.
    """
    ardurover()
    from usvmission.sim import ardupilot

    sim = ardupilot.start(*HOME, speedup=20, instance=sitl_instance(), workdir=Path(tempfile.mkdtemp()))
    plan = ROOT / "missions" / "paper" / "paper.plan"
    track = tmp_path / "track.geojson"
    try:
        for step in (["upload", "--connect", sim.url, str(plan), "--set-params"],
                     ["start", "--connect", sim.url, "--plan", str(plan)]):
            done = subprocess.run([sys.executable, "-m", "usvmission", *step], cwd=ROOT, capture_output=True,
                                  text=True, timeout=240)
            assert done.returncode == 0, done.stderr
        # 30 s to hear the first heartbeat (with --until-complete, --timeout-s bounds only that): under load (four
        # busy processes on two cores) a fresh TCP monitor heard none in the default 10 s once in four runs
        mon = usvmission("monitor", "--connect", sim.url, "--until-complete", "--track", str(track),
                         "--reconnect-s", "5", "--timeout-s", "30")
        end = time.monotonic() + 60
        while not track.exists() and time.monotonic() < end:  # the monitor is watching once it writes its track
            time.sleep(0.2)
        time.sleep(2.0)
        sim.process.send_signal(signal.SIGKILL)
        out, err = mon.communicate(timeout=120)
    finally:
        sim.stop()
    assert mon.returncode == 1, (out, err)
    lines = err.strip().splitlines()
    assert "Traceback" not in err and lines[0].startswith("warning: the link was lost"), lines
    assert lines[-1].startswith(f"error: MonitorError: the link to {sim.url} was lost: the vehicle did not come back "
                                "within 5 s"), lines
    assert len(json.loads(track.read_text())["features"][0]["geometry"]["coordinates"]) > 3
