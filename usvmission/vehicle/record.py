"""
The progress record ``monitor --progress FILE`` keeps as a mission goes: the item being sailed to, the plan's
waypoints reached (over every run of a resumed mission), and the last position under way; written atomically at
most once a second and at every waypoint, so a ground-station laptop that reboots loses nothing.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

from usvmission.errors import MissionError
from usvmission.mission.items import Mission
from usvmission.mission.resume import (
    Progress,
    mission_digest,
    progress_path,
    read_progress,
    write_progress,
)
from usvmission.vehicle.watch import Current, Event, Position, Reached

#: Seconds between two writes of the record while only the position changes.
WRITE_EVERY_S = 1.0


def start_record(path: str | Path, held: Mission, plan: Mission | None = None) -> Progress:
    """
    The record to go on with for the mission the vehicle holds: the one at ``path`` when it is of that mission
    (a monitor restarted, or a mission ``resume`` uploaded), else a fresh one (``plan`` is the vehicle's mission).

    Raises
    ------
    MissionError
        The vehicle holds neither the plan given nor the mission the record at ``path`` is of.
    """
    digest = mission_digest(held)
    try:
        old = read_progress(path)
    except MissionError:
        old = None
    if old is not None and old.mission_digest == digest:
        return old
    if plan is not None and mission_digest(plan) != digest:
        raise MissionError(f"the vehicle holds another mission than the plan given (and {path} is not of the one it "
                           "holds): upload the plan, or give the plan it flies")
    return Progress(digest, digest, tuple(range(len(held.items))), 0, (), held.home_lat_deg, held.home_lon_deg, 0.0)


class ProgressRecorder:
    """Feeds on the monitor's events and keeps ``path`` current."""

    def __init__(self, path: str | Path, record: Progress, clock: Callable[[], float] = time.monotonic,
                 waypoints: frozenset[int] = frozenset()) -> None:
        self.path = Path(path)
        self.record = record
        self.clock = clock
        #: The held mission's waypoints (vehicle seqs): those before the item first seen under way count as reached
        #: while no monitor has seen this mission under way (a monitor started after the boat passed its first
        #: waypoints, of a fresh mission or of the rest ``resume`` uploaded).
        self.waypoints = waypoints
        self.fresh = record.current == 0
        self.written_s = -1e9
        self.amended_to = ""  # set once the record on disk names the plan that replaced this one: writing stops
        write_progress(self.path, record)  # a fresh start overrides what an earlier run left

    def _write(self) -> None:
        """Write the record, unless ``amend`` has marked the one on disk as replaced (it is then left as it is)."""
        if self.amended_to:
            return
        try:
            on_disk = read_progress(self.path)
        except MissionError:
            on_disk = None
        if on_disk is not None and on_disk.amended_to and on_disk.mission_digest == self.record.mission_digest:
            self.amended_to = on_disk.amended_to
            return
        write_progress(self.path, self.record)

    def __call__(self, event: Event, running: bool) -> None:
        """One event of the monitor; ``running`` while the mission is under way."""
        r = self.record
        now = self.clock()
        urgent = False
        if isinstance(event, Current) and running and event.seq != r.current and event.seq > 0:
            r = replace(r, current=event.seq)
            if self.fresh:  # the mission is sequential: what lies before its first item seen was sailed
                passed = {r.plan_seq[k] for k in self.waypoints if k < event.seq and k < len(r.plan_seq)}
                r = replace(r, reached=tuple(sorted({*r.reached, *(s for s in passed if s > 0)})))
            self.fresh = False
            urgent = True
        elif isinstance(event, Reached) and 0 <= event.seq < len(r.plan_seq):
            seq = r.plan_seq[event.seq]
            if seq > 0 and seq not in r.reached:
                r = replace(r, reached=tuple(sorted({*r.reached, seq})))
                urgent = True
        elif isinstance(event, Position) and running and r.current > 0:
            r = replace(r, lat_deg=event.lat_deg, lon_deg=event.lon_deg, t_s=event.t_s)
        else:
            return
        self.record = r
        if urgent or now - self.written_s >= WRITE_EVERY_S:
            self._write()
            self.written_s = now

    def flush(self) -> None:
        """Write the record as it is now."""
        self._write()


def follow(recorder: ProgressRecorder, held: Mission, wait_s: float = 5.0,
           clock: Callable[[], float] = time.monotonic) -> ProgressRecorder | None:
    """
    The recorder for the vehicle's new mission, changed under way: the record ``amend`` started for it (the old
    record names its plan in ``amended_to``), or the record at the same place when it is of the new mission; None
    when none is found within ``wait_s`` (another ground station changed the mission: no record follows it).
    """
    digest = mission_digest(held)
    end = clock() + wait_s
    while True:
        try:
            old = read_progress(recorder.path)
            path = progress_path(old.amended_to) if old.amended_to else recorder.path
            new = read_progress(path)
            if new.mission_digest == digest:
                return ProgressRecorder(path, new, recorder.clock)
        except MissionError:
            pass
        if clock() >= end:
            return None
        time.sleep(0.2)
