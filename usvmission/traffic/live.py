"""
The live traffic watch: AIS lines in, targets kept (stale ones dropped), and for our boat's every position the
targets whose CPA is under the limit within the TCPA limit, each warned once an encounter (again when it closes
much more), and a note when the feed falls silent.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

from usvmission.traffic.encounter import Encounter, OwnShip, live_encounters
from usvmission.traffic.targets import STALE_S, PositionReport, StaticData, TargetTable

#: An encounter already warned of is warned again when its CPA has closed to this fraction of what was said.
CLOSER = 0.5
#: A feed that gave no line for this long is said to be silent (once, until it speaks again).
SILENT_S = 60.0
#: Below this speed over the ground our boat is taken to be stopped: its route is not used for CPA.
MOVING_MPS = 0.3


@dataclass
class WatchStats:
    """Lines and messages through the watch."""

    lines: int = 0
    messages: int = 0
    bad_lines: int = 0
    warnings: int = 0
    dropped_targets: int = 0


@dataclass
class AisWatch:
    """
    Targets from a feed, judged against our boat.

    Parameters
    ----------
    decode
        Takes one line and its time, gives what it completed (:class:`~usvmission.traffic.aivdm.AivdmDecoder`'s
        ``feed``) and keeps its problems.
    cpa_m, tcpa_s
        Warn of a target closer than ``cpa_m`` within ``tcpa_s``.
    stale_s, silent_s
        Drop a target not heard for ``stale_s``; say so when no line came for ``silent_s``.
    """

    decode: Callable[[str, float], list[PositionReport | StaticData]]
    cpa_m: float
    tcpa_s: float
    stale_s: float = STALE_S
    silent_s: float = SILENT_S
    table: TargetTable = field(init=False)
    stats: WatchStats = field(default_factory=WatchStats)
    warned: dict[int, float] = field(default_factory=dict)
    heard_s: float | None = None
    silent: bool = False
    started_s: float | None = None

    def __post_init__(self) -> None:
        self.table = TargetTable(self.stale_s)

    def feed(self, line: str, now_s: float) -> None:
        """One line from the feed at ``now_s``; a line that is not AIS is counted, never raised."""
        self.stats.lines += 1
        self.heard_s = now_s
        self.silent = False
        try:
            events = self.decode(line, now_s)
        except Exception:  # a decoder bug on a hostile line must not stop the bridge
            events = []
            self.stats.bad_lines += 1
        for ev in events:
            self.stats.messages += 1
            if isinstance(ev, PositionReport):  # judged from when it was heard, on the watch's own clock: a
                self.table.update(replace(ev, t_s=now_s), now_s)  # tag block's POSIX time is another clock
            else:
                self.table.add_static(ev)

    def tick(self, now_s: float) -> list[str]:
        """Drop stale targets; the notes to say (a silent feed, targets lost)."""
        if self.started_s is None:
            self.started_s = now_s
        notes = []
        gone = self.table.prune(now_s)
        self.stats.dropped_targets += len(gone)
        for t in gone:
            self.warned.pop(t.mmsi, None)
        since = now_s - (self.heard_s if self.heard_s is not None else self.started_s)
        if since > self.silent_s and not self.silent:
            self.silent = True
            notes.append(f"AIS feed silent for {since:.0f}s")
        return notes

    def judge(self, own: OwnShip, route: Sequence[tuple[float, float]] = ()) -> list[Encounter]:
        """The encounters to warn of now: each target under the limits, once, and again when it closed by half."""
        speed = (own.ve_mps ** 2 + own.vn_mps ** 2) ** 0.5
        found = live_encounters(own, list(self.table.targets.values()), route if speed > MOVING_MPS else (), speed,
                                self.tcpa_s)
        out = []
        for e in found:
            if not e.alarm(self.cpa_m, self.tcpa_s):
                continue
            said = self.warned.get(e.mmsi)
            if said is None or e.cpa_m < said * CLOSER:
                self.warned[e.mmsi] = e.cpa_m
                self.stats.warnings += 1
                out.append(e)
        for mmsi in [m for m in self.warned if all(e.mmsi != m or not e.alarm(self.cpa_m, self.tcpa_s) for e in found)]:
            del self.warned[mmsi]  # the encounter is over: a new one will be warned again
        return out
