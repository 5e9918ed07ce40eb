"""
`usvmission resume` on the simulated boat: a survey interrupted mid-line by a reboot, resumed from monitor's
progress record; the line sensed end to end, the counts adding up, and the refusals one line each.
"""

from __future__ import annotations

import json
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from tests.conftest import DEMO_CHART
from tests.simboat import start_boat
from usvmission.cli.main import main
from usvmission.geo import geodesic_distance_m, metric_frame
from usvmission.mission.formats.qgc_plan import write_plan
from usvmission.mission.items import Mission, MissionItem, renumber, waypoint
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.mission.resume import read_progress
from usvmission.sim.vehicle import SimVehicle

HOME = (21.83, 112.663)


def at(x: float, y: float) -> tuple[float, float]:
    lon, lat = metric_frame(HOME[1], HOME[0]).to_lonlat([x], [y])
    return float(lat[0]), float(lon[0])


def survey_plan(path: Path) -> Path:
    """Two 300 m lines 40 m apart off the demo start, a relay switched at their ends."""
    on = MissionItem(0, MavFrame.MISSION, MavCmd.DO_SET_RELAY, param1=0, param2=1)
    off = MissionItem(0, MavFrame.MISSION, MavCmd.DO_SET_RELAY, param1=0, param2=0)
    wp = [waypoint(*at(x, y), 0.0, 5.0) for x, y in [(0, -60), (300, -60), (300, -100), (0, -100), (0, -20)]]
    home = MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=round(HOME[0] * 1e7), y=round(HOME[1] * 1e7))
    items = [home, wp[0], on, wp[1], off, wp[2], on, wp[3], off, wp[4]]
    write_plan(Mission(HOME[0], HOME[1], renumber(items, MissionType.MISSION), cruise_speed_mps=2.5), path)
    return path


@contextmanager
def sailing(tmp_path: Path, speedup: float) -> Iterator[tuple[Path, Path, SimVehicle, str]]:
    """The survey uploaded to a simulated boat and started: (plan, its progress record, the boat, its URL)."""
    plan = survey_plan(tmp_path / "survey.plan")
    vehicle, port = start_boat(*HOME, speedup=speedup)
    url = f"udpout:127.0.0.1:{port}"
    try:
        assert main(["upload", "--connect", url, str(plan)]) == 0
        assert main(["start", "--connect", url, "--plan", str(plan)]) == 0
        yield plan, tmp_path / "survey.progress.json", vehicle, url
    finally:
        vehicle.stop()


def test_a_survey_rebooted_mid_line_is_resumed_with_no_gap_and_the_counts_add_up(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    with sailing(tmp_path, 20) as (plan, progress, vehicle, url):
        codes: list[int] = []
        mon = threading.Thread(target=lambda: codes.append(main(["monitor", "--connect", url, "--until-complete",
                                                                 "--plan", str(plan), "--progress", str(progress)])))
        mon.start()
        end = time.monotonic() + 60
        while time.monotonic() < end:  # until the boat is well down the second line (item 7 its end)
            if progress.exists():
                rec = read_progress(progress)
                if rec.current == 7 and geodesic_distance_m(rec.lon_deg, rec.lat_deg, *at(300, -100)[::-1]) > 150:
                    break
            time.sleep(0.05)
        vehicle.reboot(silent_s=1.0)
        mon.join(timeout=120)
        assert codes == [1]  # monitor ends: the vehicle rebooted and the mission cannot go on by itself
        first = read_progress(progress)
        assert first.current == 7 and set(first.reached) == {1, 3, 5}
        capsys.readouterr()
        assert main(["resume", "--connect", url, "--plan", str(plan), "--chart", str(DEMO_CHART), "--json"]) == 0
        report = json.loads(capsys.readouterr().out)
        assert report["stopped"]["leg_to"] == 7 and report["stopped"]["known_from"] == "progress record"
        assert report["sensors_on_at_rejoin"] == ["DO_SET_RELAY,0,1"]
        start, end_ = at(300, -100), at(0, -100)  # the interrupted line, sailed east to west
        stop, rejoin = report["stopped"], report["rejoin"]

        def d(a: tuple[float, float], b: tuple[float, float]) -> float:
            return geodesic_distance_m(a[1], a[0], b[1], b[0])

        before = d(start, (stop["lat"], stop["lon"]))  # sensed up to the stop
        after = d((rejoin["lat"], rejoin["lon"]), end_)  # sensed again from the rejoin to the line's end
        overlap = d((rejoin["lat"], rejoin["lon"]), (stop["lat"], stop["lon"]))
        assert before + after - overlap == pytest.approx(300, rel=0.02)  # the line sensed end to end: no gap
        assert before + after > 300 + 25  # the rejoin is before the stop, not after it
        assert report["done_again_m"] == pytest.approx(30, abs=1)
        assert main(["monitor", "--connect", url, "--until-complete", "--plan", str(plan),
                     "--progress", str(progress)]) == 0
        last = read_progress(progress)
        assert set(last.reached) == {1, 3, 5, 7, 9} and last.runs == 2  # every plan waypoint, over the two runs


def test_resume_refusals_are_one_line(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    plan = survey_plan(tmp_path / "survey.plan")
    other = tmp_path / "other.plan"
    survey_plan(other)
    data = json.loads(other.read_text())
    data["mission"]["items"][-1]["params"][4] += 0.001
    other.write_text(json.dumps(data))
    vehicle, port = start_boat(*HOME, speedup=20)
    url = f"udpout:127.0.0.1:{port}"
    try:
        assert main(["upload", "--connect", url, str(plan)]) == 0
        capsys.readouterr()
        assert main(["resume", "--connect", url, "--plan", str(plan)]) == 1  # never started: nothing tells
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("error: ResumeError: the vehicle's MISSION_CURRENT is item")
        assert main(["resume", "--connect", url, "--plan", str(other)]) == 1
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "holds another mission than the plan" in err[0]
    finally:
        vehicle.stop()


def test_a_monitor_killed_and_started_again_goes_on_with_the_same_record(tmp_path: Path) -> None:
    """The ground-station laptop's monitor dies mid-mission (SIGKILL); a new one carries the record on to the end."""
    import signal
    import subprocess
    import sys

    from tests.conftest import ROOT

    with sailing(tmp_path, 10) as (plan, progress, _, url):
        mon = subprocess.Popen([sys.executable, "-m", "usvmission", "monitor", "--connect", url, "--until-complete",
                                "--plan", str(plan)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        end = time.monotonic() + 60
        while time.monotonic() < end and not (progress.exists() and 3 in read_progress(progress).reached):
            time.sleep(0.05)
        mon.send_signal(signal.SIGKILL)
        mon.wait(timeout=10)
        killed = read_progress(progress)  # written atomically: whole, whenever the kill came
        assert 3 in killed.reached and 9 not in killed.reached
        assert main(["monitor", "--connect", url, "--until-complete", "--plan", str(plan)]) == 0
        last = read_progress(progress)
        assert set(last.reached) == {1, 3, 5, 7, 9} and last.runs == 1


def test_a_dry_run_writes_the_rest_and_sends_nothing_and_a_boat_on_land_is_refused(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """A record of a stop mid-line: --dry-run -o writes the resumed mission and leaves the vehicle's as it was; the
    same record with the boat on the charted land is refused naming the boat."""
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.resume import Progress, mission_digest, write_progress
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import stored_mission

    plan = survey_plan(tmp_path / "survey.plan")
    mission = read_mission_file(str(plan))
    d = mission_digest(mission)
    stop = at(150, -100)
    write_progress(tmp_path / "survey.progress.json", Progress(d, d, tuple(range(len(mission.items))), 7, (1, 3, 5),
                                                              *stop, 30.0))
    for home, ok in ((at(150, -80), True), ((21.70, 112.736), False)):
        vehicle, port = start_boat(*home, speedup=20)
        url = f"udpout:127.0.0.1:{port}"
        try:
            assert main(["upload", "--connect", url, str(plan)]) == 0
            capsys.readouterr()
            out = tmp_path / "rest.plan"
            code = main(["resume", "--connect", url, "--plan", str(plan), "--chart", str(DEMO_CHART), "--dry-run",
                         "-o", str(out)])
            said = capsys.readouterr()
            if ok:
                assert code == 0 and "dry run: nothing sent to the vehicle" in said.out
                rest = read_mission_file(str(out))
                assert [it.param2 for it in rest.items if it.command == MavCmd.DO_SET_RELAY] == [0, 1, 0]  # off, on, off
                with MavlinkLink(url) as link:
                    link.connect(timeout_s=10)
                    assert mission_digest(stored_mission(link)) == d  # the vehicle's mission as it was
            else:
                lines = said.err.strip().splitlines()
                assert code == 1 and len(lines) == 1 and "the boat" in lines[0] and "land" in lines[0], said.err
        finally:
            vehicle.stop()
