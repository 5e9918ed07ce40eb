"""
`resume` on the real ArduPilot Rover 4.6.2 SITL: a survey forced to reboot mid-line (MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN
with the force code), or switched to MANUAL mid-line, while `monitor --plan` keeps its progress record; `resume` routes back on the chart, rejoins the
line before the stop with the relay on again, and the mission runs to its end. The line has no gap, the rejoin is
clear of danger by `check`, and the waypoints reached over the two runs are the plan's.
"""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

from tests.cli.test_resume import at, survey_plan
from tests.conftest import DEMO_CHART, ROOT, ardurover
from tests.sim.test_faults_ardupilot import (
    force_reboot,
    start_with_udp_serial1,
    usvmission,
)

pytestmark = [pytest.mark.sitl, pytest.mark.ardupilot]

HOME = (21.83, 112.663)


class TrackRecorder(threading.Thread):
    """
    The positions a link hears (GLOBAL_POSITION_INT), from now until :meth:`stop`. The test's own record of where
    the boat went: a `monitor` started after `resume` missed the way back to the rejoin point when its start took a
    few seconds under load (at speedup 10 the boat covered 50 m a second).
    """

    def __init__(self, link: Any) -> None:
        super().__init__(daemon=True)
        self.link, self.track, self._halt = link, [], threading.Event()

    def run(self) -> None:
        from usvmission.errors import LinkError

        while not self._halt.is_set():
            try:
                msg = self.link.recv({"GLOBAL_POSITION_INT"}, 0.5)
            except LinkError:
                time.sleep(0.2)
                continue
            if msg is not None:
                self.track.append((msg.lat / 1e7, msg.lon / 1e7))

    def stop(self) -> list[tuple[float, float]]:
        self._halt.set()
        self.join(timeout=5)
        return list(self.track)


def run(*step: str) -> subprocess.CompletedProcess:  # type: ignore[type-arg]
    return subprocess.run([sys.executable, "-m", "usvmission", *step], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)


@pytest.mark.parametrize("stop", ["reboot", "manual"])
def test_a_survey_stopped_mid_line_resumes_with_no_gap_on_the_real_sitl(tmp_path: Path, stop: str) -> None:
    """Stopped by a forced reboot, or by the operator taking MANUAL control (the boat drifts where it is) and giving
    it back with `resume`."""
    ardurover()
    from usvmission.geo import geodesic_distance_m
    from usvmission.mission.mavenums import MavCmd, MavResult, RoverMode
    from usvmission.mission.resume import read_progress
    from usvmission.vehicle.link import MavlinkLink

    plan = survey_plan(tmp_path / "survey.plan")
    progress = tmp_path / "survey.progress.json"
    sim, serial1 = start_with_udp_serial1(HOME, 5, tmp_path / "sitl")
    second = None
    recorder: TrackRecorder | None = None
    try:
        for step in (["upload", "--connect", sim.url, str(plan)], ["start", "--connect", sim.url, "--plan", str(plan)]):
            done = run(*step)
            assert done.returncode == 0, done.stderr
        second = MavlinkLink(serial1)
        second.connect(timeout_s=30)
        mon = usvmission("monitor", "--connect", sim.url, "--until-complete", "--plan", str(plan),
                         "--track", str(tmp_path / "first.geojson"))
        end = time.monotonic() + 240
        while time.monotonic() < end:  # well down the second line (item 7 its end), sailed from x = 300 m to 0
            if progress.exists():
                rec = read_progress(progress)
                if rec.current == 7 and geodesic_distance_m(rec.lon_deg, rec.lat_deg, *at(300, -100)[::-1]) > 120:
                    break
            time.sleep(0.1)
        else:
            pytest.fail("the boat never got down the second line")
        if stop == "reboot":
            result, second = force_reboot(sim, second)
            assert result == MavResult.ACCEPTED
        else:
            result, _ = second.command(MavCmd.DO_SET_MODE, 1, float(RoverMode.MANUAL))
            assert result == MavResult.ACCEPTED
        _, err = mon.communicate(timeout=180)
        assert mon.returncode == 1 and ("rebooted" if stop == "reboot" else "left AUTO (now MANUAL)") in err, err
        first = read_progress(progress)
        assert first.current == 7 and set(first.reached) == {1, 3, 5}
        recorder = TrackRecorder(second)  # before `resume` sends the boat back
        recorder.start()
        resumed = run("resume", "--connect", sim.url, "--plan", str(plan), "--chart", str(DEMO_CHART),
                      "-o", str(tmp_path / "resumed.plan"), "--json", "--timeout-s", "60")
        assert resumed.returncode == 0, resumed.stderr
        report = json.loads(resumed.stdout)
        assert report["uploaded"]["verified"] and report["sensors_on_at_rejoin"] == ["DO_SET_RELAY,0,1"]
        # watched at once (the rest takes ~10 s at speedup 5: a `check` run first under load outlasted it at 10)
        second_run = usvmission("monitor", "--connect", sim.url, "--until-complete", "--plan", str(plan),
                                "--track", str(tmp_path / "second.geojson"))
        checked = run("check", str(tmp_path / "resumed.plan"), str(DEMO_CHART))
        assert checked.returncode == 0, checked.stdout  # the way back and the rest: no alarm
        _, err = second_run.communicate(timeout=240)
        assert second_run.returncode == 0, err
        sailed = recorder.stop()
    finally:
        if recorder is not None:
            recorder.stop()
        if second is not None:
            second.close()
        sim.stop()
    last = read_progress(progress)
    assert set(last.reached) == {1, 3, 5, 7, 9} and last.runs == 2  # the counts of the two runs add up to the plan's

    def d(a: tuple[float, float], b: tuple[float, float]) -> float:
        return geodesic_distance_m(a[1], a[0], b[1], b[0])

    stop, rejoin = (report["stopped"]["lat"], report["stopped"]["lon"]), (report["rejoin"]["lat"], report["rejoin"]["lon"])
    line_start, line_end = at(300, -100), at(0, -100)
    sensed = d(line_start, stop) + d(rejoin, line_end) - d(rejoin, stop)
    assert sensed == pytest.approx(300, rel=0.02)  # the gap along the interrupted line: none
    assert len(sailed) > 10
    near = min(d(rejoin, p) for p in sailed)
    # the boat did sail back to the rejoin point before going on down the line (after MANUAL it was still making way
    # past the stop, so Rover turned back to the point and took it as passed: 11.5 m off once)
    assert near < (10 if stop == "reboot" else 20)
    print(f"\nstopped {report['stopped']['along_leg_m']:.0f} m down the 300 m line; rejoined {report['done_again_m']:.0f} m "
          f"before it ({near:.1f} m from the rejoin point as flown); sensed {sensed:.1f} m of 300 m")
