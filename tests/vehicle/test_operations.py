"""`start` and `monitor`: refusals reported, timeouts honoured, completion detected."""

from __future__ import annotations

import time

import pytest

from tests.simboat import start_boat
from usvmission.cli.main import main
from usvmission.errors import MonitorError, VehicleRefused
from usvmission.mission.items import MissionItem
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.operations import monitor_mission, start_mission
from usvmission.vehicle.protocol import upload


def short_mission() -> tuple[MissionItem, ...]:
    return (MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000),
            MissionItem(1, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=218310000, y=1126630000),
            MissionItem(2, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=218310000, y=1126640000))


def test_start_without_mission_reports_the_vehicle_text(capsys) -> None:  # type: ignore[no-untyped-def]
    """AUTO refused: the CLI prints the vehicle's STATUSTEXT and exits 1."""
    vehicle, port = start_boat()
    try:
        code = main(["start", "--connect", f"udpout:127.0.0.1:{port}", "--ready-timeout-s", "2"])
        err = capsys.readouterr().err
        assert code == 1 and "No Mission. Can't set AUTO." in err and err.count("\n") == 1
    finally:
        vehicle.stop()


def test_arming_refused_until_ready_then_deadline() -> None:
    """A vehicle that never becomes ready: refusal with its PreArm text once the deadline passes."""
    vehicle, port = start_boat(ready_after_s=60)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            upload(link.port(), short_mission(), MissionType.MISSION)
            t0 = time.monotonic()
            with pytest.raises(VehicleRefused, match="PreArm"):
                start_mission(link, ready_timeout_s=1.5)
            assert time.monotonic() - t0 < 10
    finally:
        vehicle.stop()


def test_monitor_timeout_is_honoured() -> None:
    """A mission that never starts: MonitorError after the timeout, not before, not much after."""
    vehicle, port = start_boat()
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            t0 = time.monotonic()
            with pytest.raises(MonitorError, match="not complete after 2 s"):
                monitor_mission(link, timeout_s=2)
            assert 2 <= time.monotonic() - t0 < 4
    finally:
        vehicle.stop()


def test_start_and_monitor_to_completion(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """start then monitor: completion detected, every item reached, track written by the CLI."""
    vehicle, port = start_boat(speedup=200)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            upload(link.port(), short_mission(), MissionType.MISSION)
        assert main(["start", "--connect", f"udpout:127.0.0.1:{port}"]) == 0
        track = tmp_path / "t.geojson"
        assert main(["monitor", "--connect", f"udpout:127.0.0.1:{port}", "--until-complete", "--timeout-s", "60",
                     "--track", str(track)]) == 0
        assert vehicle.reached == [1, 2] and track.stat().st_size > 100
    finally:
        vehicle.stop()


def test_monitor_reports_a_mode_change() -> None:
    """Leaving AUTO mid-mission ends monitoring with an error naming the new mode."""
    vehicle, port = start_boat(speedup=1)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            upload(link.port(), short_mission(), MissionType.MISSION)
            start_mission(link)
            vehicle.mode = type(vehicle.mode).HOLD
            with pytest.raises(MonitorError, match="left AUTO"):
                monitor_mission(link, timeout_s=10)
    finally:
        vehicle.stop()
