"""`start` and `monitor`: refusals reported, timeouts honoured, completion detected."""

from __future__ import annotations

import time
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

from tests.simboat import start_boat
from usvmission.cli.main import main
from usvmission.errors import MonitorError, StartRefused, VehicleRefused
from usvmission.mission.items import Mission, MissionItem
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.operations import StartCheck, monitor_mission, start_mission
from usvmission.vehicle.protocol import upload

#: A start check for open water: every straight leg is safe (what a chart check says far from any danger).
OPEN_WATER = StartCheck(leg_check=lambda a, b: None)


def short_mission() -> tuple[MissionItem, ...]:
    return (MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000),
            MissionItem(1, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=218310000, y=1126630000),
            MissionItem(2, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=218310000, y=1126640000))


def as_mission(items: tuple[MissionItem, ...]) -> Mission:
    return Mission(items[0].lat_deg, items[0].lon_deg, items)


@contextmanager
def ready(port: int, items: tuple[MissionItem, ...] | None = None) -> Iterator[MavlinkLink]:
    """A link to the boat once it says it is ready, with ``items`` uploaded as its mission (if given)."""
    with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
        link.connect(timeout_s=5)
        link.wait_ready()
        if items is not None:
            upload(link.port(), items, MissionType.MISSION)
        yield link


def test_start_without_mission_is_refused(capsys) -> None:  # type: ignore[no-untyped-def]
    """The CLI refuses before touching the vehicle (one line, exit 1); unchecked, AUTO is refused with its text."""
    vehicle, port = start_boat()
    try:
        code = main(["start", "--connect", f"udpout:127.0.0.1:{port}", "--ready-timeout-s", "2"])
        err = capsys.readouterr().err
        assert code == 1 and "StartRefused: the vehicle holds no mission" in err and err.count("\n") == 1
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            with pytest.raises(VehicleRefused, match="No Mission. Can't set AUTO."):
                start_mission(link, ready_timeout_s=2, check=None)
    finally:
        vehicle.stop()


def test_arming_refused_until_ready_then_deadline() -> None:
    """A vehicle that never becomes ready: refusal with its PreArm text once the deadline passes."""
    vehicle, port = start_boat(ready_after_s=60)
    try:
        with ready(port, short_mission()) as link:
            t0 = time.monotonic()
            with pytest.raises(VehicleRefused, match="PreArm"):
                start_mission(link, ready_timeout_s=1.5, check=StartCheck(expected=as_mission(short_mission())))
            assert time.monotonic() - t0 < 60  # a guard against a hang, not a timing (those are in bench/)
    finally:
        vehicle.stop()


def test_monitor_without_until_complete_watches_for_the_timeout() -> None:
    """Without --until-complete the timeout is how long to watch: it returns then, not before, not much after."""
    vehicle, port = start_boat()
    try:
        with ready(port, short_mission()) as link:
            t0 = time.monotonic()
            result = monitor_mission(link, timeout_s=2, until_complete=False)
            assert time.monotonic() - t0 >= 2 and not result.completed and result.waypoints == 2  # watched the 2 s
    finally:
        vehicle.stop()


def test_monitor_of_a_mission_never_started_says_so() -> None:
    """--until-complete on an uploaded mission nobody started: an error naming `usvmission start`, after stall_s."""
    vehicle, port = start_boat(speedup=20)
    try:
        with ready(port, short_mission()) as link:
            with pytest.raises(MonitorError, match=r"not armed \(it is in HOLD\): its mission has not started after \d+ s of "
                                                       r"vehicle time.*usvmission start"):
                monitor_mission(link, timeout_s=1, stall_s=10)
    finally:
        vehicle.stop()


def test_monitor_has_no_wall_deadline_at_real_speed() -> None:
    """
    A mission at real speed that lasts longer than the (shortened) deadline completes: --until-complete has
    none. The old monitor failed every mission longer than its 600 s here; the deadline is cut to 2 s instead.
    """
    vehicle, port = start_boat(speedup=1)
    items = (MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000),
             MissionItem(1, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=218300500, y=1126630000),
             MissionItem(2, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=218300500, y=1126630600))
    try:
        with ready(port, items) as link:
            start_mission(link)
            result = monitor_mission(link, timeout_s=2, until_complete=True)
        assert result.completed and result.wall_s > 2 and result.reached == [1, 2] and result.waypoints == 2
    finally:
        vehicle.stop()


def test_monitor_reports_a_stopped_boat_as_not_progressing() -> None:
    """A boat that stops short of its waypoint (motor failure: speed 0) is not progressing, by vehicle time."""
    vehicle, port = start_boat(speedup=50)
    try:
        with ready(port, short_mission()) as link:
            start_mission(link, check=OPEN_WATER)
            import threading

            threading.Timer(0.5, lambda: setattr(vehicle, "speed_mps", 0.0)).start()
            with pytest.raises(MonitorError, match=r"not progressing: \d+ s without coming nearer item 1 .*of 2 waypoints"):
                monitor_mission(link, stall_s=20)
    finally:
        vehicle.stop()


def test_monitor_reports_a_vehicle_that_goes_silent() -> None:
    """A vehicle that stops sending anything mid-mission (it crashed): one error saying so, not a hang."""
    vehicle, port = start_boat(speedup=5)
    try:
        with ready(port, short_mission()) as link:
            start_mission(link, check=OPEN_WATER)
            import threading

            threading.Timer(1.0, lambda: setattr(vehicle, "crashed", True)).start()
            t0 = time.monotonic()
            with pytest.raises(MonitorError, match="nothing heard from the vehicle for"):
                monitor_mission(link, silent_s=3)
            assert time.monotonic() - t0 < 60  # a guard against a hang, not a timing
    finally:
        vehicle.stop()


def test_start_refuses_a_boat_away_from_the_mission_start() -> None:
    """
    The boat is 2 km from the mission: start names the distance and what to do, and the boat stays where it is;
    with the plan it compares against the plan's start; with a leg check saying unsafe it names the reason.
    """
    vehicle, port = start_boat(home_lat=21.81)
    try:
        with ready(port, short_mission()) as link:
            with pytest.raises(StartRefused, match=r"the boat is 23\d\d m from the mission's first waypoint \(item 1\).*"
                                                   r"--from-vehicle"):
                start_mission(link)
            with pytest.raises(StartRefused, match=r"22\d\d m from the mission's start and 23\d\d m"):
                start_mission(link, check=StartCheck(expected=as_mission(short_mission())))
            with pytest.raises(StartRefused, match="the straight leg there is not safe: crosses a reef"):
                start_mission(link, check=StartCheck(leg_check=lambda a, b: "crosses a reef"))
            assert not vehicle.armed and vehicle.mode != type(vehicle.mode).AUTO
            start_mission(link, check=OPEN_WATER)  # a chart that says the leg is safe lets it go
            assert vehicle.armed
    finally:
        vehicle.stop()


def test_start_refuses_no_mission_and_another_mission() -> None:
    """No mission on the vehicle, or not the one given: a clear refusal, the vehicle left as it was."""
    vehicle, port = start_boat()
    try:
        with ready(port) as link:
            with pytest.raises(StartRefused, match="holds no mission: upload one first"):
                start_mission(link)
            upload(link.port(), short_mission(), MissionType.MISSION)
            other = list(short_mission())
            other[2] = MissionItem(2, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=218320000, y=1126640000)
            with pytest.raises(StartRefused, match="holds a different mission than the one given .*item 2"):
                start_mission(link, check=StartCheck(expected=as_mission(tuple(other))))
            assert not vehicle.armed
    finally:
        vehicle.stop()


def test_start_and_monitor_to_completion(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """start then monitor (separate commands, as a user runs them): completion, every item reached, track written."""
    vehicle, port = start_boat(speedup=20)
    try:
        with ready(port, short_mission()):
            pass
        wp = tmp_path / "short.waypoints"
        from usvmission.mission.formats.wpl import write_waypoints

        write_waypoints(as_mission(short_mission()), wp)
        assert main(["start", "--connect", f"udpout:127.0.0.1:{port}", "--plan", str(wp)]) == 0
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
        with ready(port, short_mission()) as link:
            start_mission(link, check=OPEN_WATER)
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
        with ready(port) as link:
            for k, target in enumerate([(218310000, 1126640000), (218300000, 1126650000), (218310000, 1126630000)]):
                upload(link.port(), mission_to(*target), MissionType.MISSION)
                start_mission(link, check=OPEN_WATER)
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
        with ready(port, mission_to(218310000, 1126640000)) as link:
            start_mission(link, check=OPEN_WATER)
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
        assert main(["start", "--connect", url, "--plan", str(wp)]) == 0  # its own start: the boat is there
        import contextlib
        import io

        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            code = main(["monitor", "--connect", url, "--until-complete", "--chart", str(DEMO_CHART)])
        line = err.getvalue().strip().splitlines()[-1]
        assert code == 1 and "vehicle aground at 21." in line and ("charted depth" in line or "on charted land" in line)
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
        assert main(["start", "--connect", url, "--plan", str(wp)]) == 0
        capsys.readouterr()
        assert main(["monitor", "--connect", url, "--until-complete", "--timeout-s", "60", "--chart", str(DEMO_CHART)]) == 0
        out = capsys.readouterr()
        warnings = [ln for ln in out.err.splitlines() if ln.startswith("warning: ")]
        assert any("on charted land" in w for w in warnings) and any(" m clearance of " in w or "depth" in w
                                                                     for w in warnings)
        assert "safety warnings" in out.out
    finally:
        vehicle.stop()


def test_start_never_sends_the_boat_across_charted_shallows(capsys, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """
    The issue's second mission: the boat is at the paper mission's goal (where mission 1 ended) and the paper
    mission is uploaded again. With the plan, start refuses (the boat is not at its start); with the chart, it
    refuses because the straight leg to item 2 is unsafe by the chart; the boat stays where it is, disarmed.
    """
    from tests.conftest import DEMO_CHART, ROOT
    from usvmission.sim.grounding import grounding_area

    plan = ROOT / "missions" / "paper" / "paper.plan"
    water, frame = grounding_area([str(DEMO_CHART)], 1.2)
    vehicle, port = start_boat(home_lat=21.9256, home_lon=112.8218, speedup=100, water=water, frame=frame)
    url = f"udpout:127.0.0.1:{port}"
    try:
        assert main(["upload", "--connect", url, str(plan)]) == 0
        capsys.readouterr()
        assert main(["start", "--connect", url, "--plan", str(plan)]) == 1
        err = capsys.readouterr().err
        assert "StartRefused: the boat is" in err and "from the mission's start" in err and "--from-vehicle" in err
        assert main(["start", "--connect", url, "--chart", str(DEMO_CHART)]) == 1
        err = capsys.readouterr().err
        assert "the straight leg there is not safe: LNDARE: crosses land at" in err and err.count("\n") == 1
        time.sleep(0.5)
        lon, lat = vehicle.position_lonlat()
        assert not vehicle.armed and abs(lat - 21.9256) < 1e-5 and abs(lon - 112.8218) < 1e-5 and not vehicle.groundings
    finally:
        vehicle.stop()


def test_a_vehicle_that_reboots_mid_mission_is_named_once_and_watched_after(capsys, tmp_path) -> None:  # type: ignore[no-untyped-def]
    """
    A reboot mid-mission (silent, then booting, disarmed in MANUAL, its clock from zero): monitor says once that
    it rebooted at item k of n, keeps watching, and ends with one line saying the mission cannot go on by itself;
    the track is kept to the last position.
    """
    import json
    import threading

    vehicle, port = start_boat(speedup=5)
    try:
        with ready(port, short_mission()) as link:
            start_mission(link, check=OPEN_WATER)
        threading.Timer(1.5, vehicle.reboot).start()
        track = tmp_path / "track.geojson"
        assert main(["monitor", "--connect", f"udpout:127.0.0.1:{port}", "--until-complete",
                     "--track", str(track)]) == 1
        err = capsys.readouterr().err.strip().splitlines()
        assert sum("rebooted" in line and "at item" in line for line in err) == 2  # the note once, the verdict once
        assert err[-1].startswith("error: MonitorError: the vehicle rebooted at item ")
        assert "is now disarmed in MANUAL: the mission cannot go on by itself" in err[-1]
        coords = json.loads(track.read_text())["features"][0]["geometry"]["coordinates"]
        assert len(coords) > 3
    finally:
        vehicle.stop()
