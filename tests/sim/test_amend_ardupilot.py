"""
`amend` on the real ArduPilot Rover 4.6.2 SITL, mid-mission: a task point added and a no-go area drawn across the
remaining route while `monitor --plan` watches on another port. Rover keeps its current index and sails on to the
amended item there; the boat never holds, goes round the area and by the new point, and the monitor follows the new
mission to its end. The hold is measured from the boat's own reported speeds.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from tests.cli.test_amend import NO_GO, TASK, amend_args, line_plan, nearest_m, track_of
from tests.cli.test_resume import HOME
from tests.conftest import ROOT, ardurover
from tests.sim.test_faults_ardupilot import start_with_udp_serial1, usvmission

pytestmark = [pytest.mark.sitl, pytest.mark.ardupilot]


def run(*step: str) -> subprocess.CompletedProcess:  # type: ignore[type-arg]
    return subprocess.run([sys.executable, "-m", "usvmission", *step], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)


def test_a_task_point_and_a_no_go_area_amended_in_mid_mission_on_the_real_sitl(tmp_path) -> None:  # type: ignore[no-untyped-def]
    ardurover()
    import time

    from usvmission.mission.resume import read_progress

    plan = line_plan(tmp_path / "line.plan")
    sim, serial1 = start_with_udp_serial1(HOME, 10, tmp_path / "sitl")  # amend's own link, as a radio's
    try:
        for step in (["upload", "--connect", sim.url, str(plan)], ["start", "--connect", sim.url, "--plan", str(plan)]):
            done = run(*step)
            assert done.returncode == 0, done.stderr
        mon = usvmission("monitor", "--connect", sim.url, "--until-complete", "--plan", str(plan),
                         "--track", str(tmp_path / "track.geojson"))
        progress = tmp_path / "line.progress.json"
        end = time.monotonic() + 120
        while time.monotonic() < end:  # under way on the first long leg (item 2)
            if progress.exists() and read_progress(progress).current == 2:
                break
            time.sleep(0.2)
        else:
            pytest.fail("the boat never got onto its second leg")
        t_amend = time.monotonic()
        done = run(*amend_args(serial1, plan, "--add", f"{TASK[0]},{TASK[1]}", "--avoid-circle",
                               ",".join(map(str, NO_GO)), "--json", "--timeout-s", "60"))
        assert done.returncode == 0, done.stderr
        report = json.loads(done.stdout)
        amend_s = time.monotonic() - t_amend
        out, err = mon.communicate(timeout=400)
        assert mon.returncode == 0, err
    finally:
        sim.stop()
    up = report["uploaded"]
    assert up["verified"] and up["mode"] == "AUTO" and report["current"] == 2  # Rover kept its index
    assert "the vehicle's mission changed under way" in err, (out, err)
    n = report["items"]["after"] - 1
    assert f"mission complete: {n} of {n} waypoints reached" in out
    track, t_s = track_of(tmp_path / "track.geojson")
    clear_m = nearest_m(track, NO_GO[:2]) - NO_GO[2]
    assert clear_m > 0  # never into the no-go area
    assert nearest_m(track, TASK) < 10.0  # by the added task point
    from usvmission.geo import metric_frame

    x, y = metric_frame(HOME[1], HOME[0]).to_xy(track[:, 0], track[:, 1])
    speed = np.hypot(np.diff(x), np.diff(y)) / np.maximum(np.diff(t_s), 1e-3)
    moving = speed[5:-5]  # the start and the end of the mission are the boat's own
    assert up["held_s"] == 0.0 and np.percentile(moving, 1) > 0.3  # it never held for the upload
    print(f"\namend: upload {up['upload_s']:.2f} s in AUTO at {up['speed_before_mps']:.1f} m/s, lowest "
          f"{up['lowest_speed_after_mps']} m/s after, held {up['held_s']} s; {report['rerouted_legs']} legs routed "
          f"anew; track {clear_m:.1f} m outside the no-go circle; the amend command took {amend_s:.1f} s wall")
