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
            link.wait_ready()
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
            link.wait_ready()
            t0 = time.monotonic()
            with pytest.raises(MonitorError, match="not complete after 2 s"):
                monitor_mission(link, timeout_s=2)
            assert 2 <= time.monotonic() - t0 < 4
    finally:
        vehicle.stop()


def test_start_and_monitor_to_completion(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """start then monitor (separate commands, as a user runs them): completion, every item reached, track written."""
    vehicle, port = start_boat(speedup=20)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            link.wait_ready()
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
            link.wait_ready()
            upload(link.port(), short_mission(), MissionType.MISSION)
            start_mission(link)
            import threading

            threading.Timer(1.0, lambda: setattr(vehicle, "mode", type(vehicle.mode).HOLD)).start()  # mid-mission
            with pytest.raises(MonitorError, match=r"left AUTO \(now HOLD\)"):
                monitor_mission(link, timeout_s=10)
    finally:
        vehicle.stop()


def mission_to(lat_e7: int, lon_e7: int) -> tuple[MissionItem, ...]:
    return (MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000),
            MissionItem(1, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=lat_e7, y=lon_e7))


def test_two_missions_in_a_row_both_fly() -> None:
    """Upload, start, monitor; then a second mission: start restarts it from item 1 and it completes too (7.1)."""
    vehicle, port = start_boat(speedup=200)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            link.wait_ready()
            for k, target in enumerate([(218310000, 1126640000), (218300000, 1126650000), (218310000, 1126630000)]):
                upload(link.port(), mission_to(*target), MissionType.MISSION)
                start_mission(link)
                result = monitor_mission(link, timeout_s=30)
                assert result.completed and result.reached == [1], k
                lon, lat = vehicle.position_lonlat()
                assert abs(lat - target[0] / 1e7) < 1e-4 and abs(lon - target[1] / 1e7) < 1e-4, k
    finally:
        vehicle.stop()


def test_monitor_does_not_take_a_stale_complete_for_the_new_mission() -> None:
    """After a finished mission, a new upload started the old way (AUTO + arm only) does not move: monitor says so."""
    vehicle, port = start_boat(speedup=200)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            link.wait_ready()
            upload(link.port(), mission_to(218310000, 1126640000), MissionType.MISSION)
            start_mission(link)
            monitor_mission(link, timeout_s=30)
            upload(link.port(), mission_to(218300000, 1126650000), MissionType.MISSION)
            link.command(MavCmd.DO_SET_MODE, 1, 10.0)  # already AUTO and armed: ArduPilot stays put
            link.command(MavCmd.COMPONENT_ARM_DISARM, 1)
            with pytest.raises(MonitorError, match="previous mission complete.*usvmission start"):
                monitor_mission(link, timeout_s=30, stall_s=20)
    finally:
        vehicle.stop()


def test_grounding_fails_monitor_naming_where(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """A hand-drawn .waypoints straight across an island on the demo chart: monitor exits 1 naming the grounding."""
    from tests.conftest import DEMO_CHART
    from usvmission.sim.grounding import grounding_area

    wp = tmp_path / "across.waypoints"
    wp.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t21.83\t112.663\t0\t1\n"
                  "1\t0\t3\t16\t0\t0\t0\t0\t21.71449\t112.573625\t0\t1\n")
    water, frame = grounding_area([str(DEMO_CHART)], 1.2)
    vehicle, port = start_boat(speedup=2000, water=water, frame=frame)
    url = f"udpout:127.0.0.1:{port}"
    try:
        assert main(["upload", "--connect", url, str(wp)]) == 0
        assert main(["start", "--connect", url]) == 0
        import contextlib
        import io

        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            code = main(["monitor", "--connect", url, "--until-complete", "--timeout-s", "60"])
        line = err.getvalue().strip()
        assert code == 1 and "aground at" in line and "\n" not in line
        assert vehicle.aground and vehicle.reached == []
    finally:
        vehicle.stop()


def test_monitor_with_chart_warns_near_dangers(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """`monitor --chart`: the same leg on a boat that does not ground warns, once per episode, as it leaves the water."""
    from tests.conftest import DEMO_CHART

    wp = tmp_path / "across.waypoints"
    wp.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t21.83\t112.663\t0\t1\n"
                  "1\t0\t3\t16\t0\t0\t0\t0\t21.71449\t112.573625\t0\t1\n")
    vehicle, port = start_boat(speedup=2000)
    url = f"udpout:127.0.0.1:{port}"
    try:
        assert main(["upload", "--connect", url, str(wp)]) == 0
        assert main(["start", "--connect", url]) == 0
        capsys.readouterr()
        assert main(["monitor", "--connect", url, "--until-complete", "--timeout-s", "60", "--chart", str(DEMO_CHART)]) == 0
        out = capsys.readouterr()
        warnings = [ln for ln in out.err.splitlines() if ln.startswith("warning: ")]
        assert any("on charted land" in w for w in warnings) and any(" m clearance of " in w or "depth" in w
                                                                     for w in warnings)
        assert "safety warnings" in out.out
    finally:
        vehicle.stop()
