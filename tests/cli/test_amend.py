"""
`usvmission amend` on the simulated boat: a task point added and a no-go area drawn across the rest while the boat
sails; the boat goes on without a restart, round the area and by the new point, `monitor` follows the new mission,
and bad requests are one line each with the vehicle's mission left as it was.
"""

from __future__ import annotations

import json
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest

from tests.cli.test_resume import HOME, at
from tests.conftest import DEMO_CHART, ROOT
from tests.simboat import start_boat
from usvmission.cli.main import main
from usvmission.geo import geodesic_distance_m
from usvmission.mission.formats.qgc_plan import write_plan
from usvmission.mission.items import Mission, MissionItem, renumber, waypoint
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.mission.resume import mission_digest, read_progress
from usvmission.sim.vehicle import SimVehicle

#: The no-go circle drawn across the last leg, and the task point added.
NO_GO = (*at(300, -300), 40.0)
TASK = at(400, -150)


def line_plan(path: Path) -> Path:
    """Four legs off the demo start, all in open water (checked clean on the demo chart)."""
    wp = [waypoint(*at(x, y), 0.0, 5.0) for x, y in [(0, -60), (600, -60), (600, -300), (0, -300)]]
    home = MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=round(HOME[0] * 1e7), y=round(HOME[1] * 1e7))
    write_plan(Mission(HOME[0], HOME[1], renumber([home, *wp], MissionType.MISSION), cruise_speed_mps=2.5), path)
    return path


def amend_args(url: str, plan: Path, *more: str) -> list[str]:
    return ["amend", "--connect", url, "--plan", str(plan), "--chart", str(DEMO_CHART), *more]


def track_of(path: Path) -> tuple[np.ndarray, np.ndarray]:
    feature = json.loads(path.read_text())["features"][0]
    return np.array(feature["geometry"]["coordinates"])[:, :2], np.array(feature["properties"]["time_s"])


def nearest_m(track: np.ndarray, point: tuple[float, float]) -> float:
    return min(geodesic_distance_m(lon, lat, point[1], point[0]) for lon, lat in track)


@contextmanager
def sailing_line(tmp_path: Path, speedup: float) -> Iterator[tuple[Path, SimVehicle, str]]:
    """The line plan uploaded to a simulated boat, started, and under way on its first long leg (item 2)."""
    plan = line_plan(tmp_path / "line.plan")
    vehicle, port = start_boat(*HOME, speedup=speedup)
    url = f"udpout:127.0.0.1:{port}"
    try:
        assert main(["upload", "--connect", url, str(plan)]) == 0
        assert main(["start", "--connect", url, "--plan", str(plan)]) == 0
        end = time.monotonic() + 60
        while vehicle.current < 2 and time.monotonic() < end:
            time.sleep(0.1)
        yield plan, vehicle, url
    finally:
        vehicle.stop()


def test_a_task_point_and_a_no_go_area_are_amended_in_while_the_boat_sails_on(tmp_path: Path) -> None:
    with sailing_line(tmp_path, 20) as (plan, vehicle, url):
        mon = subprocess.Popen([sys.executable, "-m", "usvmission", "monitor", "--connect", url, "--until-complete",
                                "--plan", str(plan), "--track", str(tmp_path / "track.geojson")], cwd=ROOT,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        done = subprocess.run([sys.executable, "-m", "usvmission", *amend_args(
            url, plan, "--add", f"{TASK[0]},{TASK[1]}", "--avoid-circle", ",".join(map(str, NO_GO)), "--json")],
            cwd=ROOT, capture_output=True, text=True, timeout=180)
        assert done.returncode == 0, done.stderr
        report = json.loads(done.stdout)
        out, err = mon.communicate(timeout=300)
    assert mon.returncode == 0, err
    assert report["uploaded"]["verified"] and report["uploaded"]["mode"] == "AUTO"
    assert report["uploaded"]["held_s"] == 0.0  # it never held: the upload is all the boat noticed
    assert report["rerouted_legs"] >= 3 and len(report["added"]) == 1
    amended = tmp_path / "line-amended.plan"
    assert report["file"] == str(amended) and amended.exists()
    assert "the vehicle's mission changed under way" in err
    n = report["items"]["after"] - 1  # every item of the amended mission is a waypoint here
    assert f"mission complete: {n} of {n} waypoints reached" in out  # monitor followed the new mission
    track, _ = track_of(tmp_path / "track.geojson")
    assert nearest_m(track, NO_GO[:2]) > NO_GO[2]  # round the no-go area, never in it
    assert nearest_m(track, TASK) < 6.0  # and by the new task point (WP_RADIUS 5 m)
    old, new = read_progress(tmp_path / "line.progress.json"), read_progress(tmp_path / "line-amended.progress.json")
    assert old.amended_to == str(amended.resolve())
    from usvmission.mission.files import read_mission_file

    assert new.plan_digest == mission_digest(read_mission_file(str(amended)))
    assert len(new.reached) == n  # the record the monitor went on with counts every waypoint of the new mission


def test_bad_amendments_are_one_line_each_and_leave_the_vehicle_mission_as_it_was(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import stored_mission

    with sailing_line(tmp_path, 5) as (plan, vehicle, url):
        with MavlinkLink(url) as link:
            link.connect(timeout_s=10)
            before = mission_digest(stored_mission(link))
        capsys.readouterr()
        boat = vehicle.position_lonlat()
        for more, said in (
                (["--add", "21.70,112.736"], "land"),  # the charted island south of the start
                (["--remove", "1"], "item 1 cannot be removed: already passed"),
                ([], "nothing to change"),
                (["--add", "21.8,112.7,-5"], "the hold must be 0 s or more"),
                (["--avoid-circle", f"{boat[1]},{boat[0]},80"], "the boat"),  # drawn round the boat itself
                (["--add", f"{NO_GO[0]},{NO_GO[1]}", "--avoid-circle", ",".join(map(str, NO_GO))], "no-go area"),
                (["--avoid", str(tmp_path / "missing.geojson")], "no-go area 'missing': cannot read"),
        ):
            code = main(amend_args(url, plan, *more))
            err = capsys.readouterr().err.strip().splitlines()
            assert code == 1 and len(err) == 1 and said in err[0], (more, err)
        with MavlinkLink(url) as link:
            link.connect(timeout_s=10)
            assert mission_digest(stored_mission(link)) == before
        silent = ["amend", "--connect", "udpout:127.0.0.1:9", "--timeout-s", "2", "--plan", str(plan), "--chart",
                  str(DEMO_CHART), "--add", f"{TASK[0]},{TASK[1]}"]  # nothing answers there
        code = main(silent)
        err = capsys.readouterr().err.strip().splitlines()
        assert code == 1 and len(err) == 1 and "no answer from the vehicle at autopilot HEARTBEAT" in err[0], err
    assert not (tmp_path / "line-amended.plan").exists()  # nothing written for a change not sent
    assert not (tmp_path / "line-amended.progress.json").exists()


def test_a_dry_run_writes_the_amended_plan_and_resume_follows_an_amended_record(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """--dry-run writes the amended plan and sends nothing; once that plan is aboard and the old record points on to
    it (as amend leaves them), resume goes on with the amended plan's own record."""
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.resume import Progress, write_progress
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import stored_mission

    corner = at(600, -300)
    with sailing_line(tmp_path, 5) as (plan, _, url):
        out = tmp_path / "dry.plan"
        assert main(amend_args(url, plan, "--remove", "3", "--dry-run", "-o", str(out))) == 0
        assert "dry run: nothing sent" in capsys.readouterr().out
        dry = read_mission_file(str(out))
        assert min(geodesic_distance_m(it.lon_deg, it.lat_deg, corner[1], corner[0]) for it in dry.waypoints()) > 50
        with MavlinkLink(url) as link:
            link.connect(timeout_s=10)
            assert mission_digest(stored_mission(link)) == mission_digest(read_mission_file(str(plan)))
        assert main(["upload", "--connect", url, str(out)]) == 0  # as amend would have sent it
        d, old = mission_digest(dry), mission_digest(read_mission_file(str(plan)))
        stop = at(300, -60)
        write_progress(tmp_path / "line.progress.json", Progress(old, old, tuple(range(5)), 2, (1,), *stop, 9.0,
                                                                 amended_to=str(out)))
        write_progress(tmp_path / "dry.progress.json", Progress(d, d, tuple(range(len(dry.items))), 2, (1,), *stop, 9.0))
        capsys.readouterr()
        assert main(["resume", "--connect", url, "--plan", str(plan), "--dry-run", "--json"]) == 0
        said = capsys.readouterr()
        assert f"resuming {out}" in said.err
        assert json.loads(said.out)["stopped"]["leg_to"] == 2  # from the amended plan's record
    with pytest.raises(SystemExit):
        main(["amend", "--connect", url])  # --chart is required: argparse's own usage error
