"""The progress record monitor keeps: written as the mission goes, left alone once `amend` points it on."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from usvmission.mission.resume import Progress, read_progress, write_progress
from usvmission.vehicle.record import ProgressRecorder, follow
from usvmission.vehicle.watch import Current, Position, Reached


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def record(digest: str = "a" * 16, n: int = 5) -> Progress:
    return Progress(digest, digest, tuple(range(n)), 0, (), 21.83, 112.663, 0.0)


def test_the_record_follows_the_mission_and_stops_where_amend_pointed_it_on(tmp_path: Path) -> None:
    path = tmp_path / "line.progress.json"
    clock = Clock()
    rec = ProgressRecorder(path, record(), clock)
    rec(Current(2, 1), True)
    rec(Reached(1), True)
    assert read_progress(path).current == 2 and read_progress(path).reached == (1,)
    write_progress(path, replace(read_progress(path), amended_to=str(tmp_path / "line-amended.plan")))  # amend's
    clock.t += 5
    rec(Position(9.0, 21.84, 112.67), True)
    rec(Reached(2), True)
    rec.flush()
    on_disk = read_progress(path)
    assert on_disk.amended_to and on_disk.reached == (1,)  # the pointer is never overwritten
    assert rec.amended_to == str(tmp_path / "line-amended.plan")


def test_follow_finds_the_amended_plans_record_or_none(tmp_path: Path) -> None:
    from usvmission.mission.items import Mission, MissionItem, renumber
    from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
    from usvmission.mission.resume import mission_digest

    path = tmp_path / "line.progress.json"
    rec = ProgressRecorder(path, record())
    home = MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000)
    new = Mission(21.83, 112.663, renumber([home, replace(home, x=218310000)], MissionType.MISSION))
    ticks = iter(range(100))
    assert follow(rec, new, wait_s=2.0, clock=lambda: float(next(ticks))) is None  # nobody wrote one for it
    d = mission_digest(new)
    write_progress(tmp_path / "line-amended.progress.json", replace(record(d, 2), current=1))
    write_progress(path, replace(read_progress(path), amended_to=str(tmp_path / "line-amended.plan")))
    got = follow(rec, new, wait_s=0.0)
    assert got is not None and got.path == tmp_path / "line-amended.progress.json" and got.record.current == 1


def test_a_fresh_record_counts_the_waypoints_passed_before_the_monitor_started(tmp_path: Path) -> None:
    path = tmp_path / "line.progress.json"
    rec = ProgressRecorder(path, record(n=6), waypoints=frozenset({1, 3, 4, 5}))  # item 2 a command
    rec(Current(4, 1), True)  # first seen under way on the leg to item 4
    assert read_progress(path).reached == (1, 3)
    rec(Reached(4), True)
    rec(Current(5, 1), True)
    assert read_progress(path).reached == (1, 3, 4)
    again = ProgressRecorder(path, read_progress(path), waypoints=frozenset({1, 3, 4, 5}))  # a record carried on
    again(Current(5, 1), True)
    assert read_progress(path).reached == (1, 3, 4)


def test_the_record_resume_wrote_counts_what_its_rest_passed_before_the_monitor_started(tmp_path: Path) -> None:
    """
    `resume` writes the record of the rest it uploads (item 0 current, the first run's waypoints reached); a monitor
    started once the boat had passed the rejoin point lost it from the count (a CI rehearsal under load: {1, 3, 5, 9}
    of {1, 3, 5, 7, 9}).
    """
    path = tmp_path / "survey.progress.json"
    # the rest: home, the way back (plan seq 0: not the plan's), the rejoin on the leg to plan item 7, then 9
    resumed = Progress("p" * 16, "r" * 16, (0, 0, 7, 8, 9), 0, (1, 3, 5), 21.83, 112.663, 0.0, 2)
    rec = ProgressRecorder(path, resumed, waypoints=frozenset({1, 2, 4}))
    rec(Current(4, 1), True)  # first seen under way on the leg to its item 4 (plan 9)
    assert read_progress(path).reached == (1, 3, 5, 7)
    rec(Reached(4), True)
    assert read_progress(path).reached == (1, 3, 5, 7, 9) and read_progress(path).runs == 2
