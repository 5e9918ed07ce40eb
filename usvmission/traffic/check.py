"""
A planned route against recorded AIS traffic: the lanes it crosses and the ships that would pass within the
CPA limit at the planned times.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace

from usvmission.traffic.encounter import (
    Encounter,
    LaneCrossing,
    lane_crossings,
    planned_encounters,
)
from usvmission.traffic.targets import PositionReport, StaticData

#: Defaults of ``--cpa-m`` and ``--tcpa-s``: a small boat keeps a quarter mile from a ship, judged 15 min ahead.
CPA_M = 463.0
TCPA_S = 900.0


@dataclass(frozen=True)
class TrafficReport:
    """What recorded traffic means for one planned route."""

    targets: int
    reports: int
    timed: bool
    depart_s: float
    recorded_from_s: float | None
    recorded_to_s: float | None
    cpa_m: float
    horizon_s: float
    encounters: tuple[Encounter, ...]
    lanes: tuple[LaneCrossing, ...]
    notes: tuple[str, ...] = field(default=())

    @property
    def close(self) -> tuple[Encounter, ...]:
        """The encounters closer than the CPA limit."""
        return tuple(e for e in self.encounters if e.cpa_m < self.cpa_m)

    def as_dict(self) -> dict[str, object]:
        return {"targets": self.targets, "reports": self.reports, "timed": self.timed,
                "recorded_from_s": self.recorded_from_s, "recorded_to_s": self.recorded_to_s,
                "cpa_m": self.cpa_m, "horizon_s": self.horizon_s,
                "close": [e.as_dict() for e in self.close], "nearest": [e.as_dict() for e in self.encounters[:10]],
                "lane_crossings": [c.as_dict() for c in self.lanes], "notes": list(self.notes)}


def labels_of(statics: Sequence[StaticData]) -> dict[int, str]:
    """``NAME (MMSI)`` by MMSI, the newest name heard."""
    out: dict[int, str] = {}
    for s in statics:
        if s.name.strip():
            out[s.mmsi] = f"{s.name.strip()} ({s.mmsi})"
    return out


def check_traffic(route: Sequence[tuple[float, float]], times_s: Sequence[float], reports: Sequence[PositionReport],
                  statics: Sequence[StaticData], cpa_m: float = CPA_M, horizon_s: float = TCPA_S) -> TrafficReport:
    """
    Judge a planned route against a recording.

    Parameters
    ----------
    route, times_s
        The route's vertices (lat, lon) and the planned time at each (POSIX seconds).
    reports, statics
        The recording's position reports and static data. Reports without receiver times are a snapshot:
        each ship's last report is taken as heard at departure.
    cpa_m, horizon_s
        The CPA limit, and how long beyond its last report a ship's course and speed are trusted.
    """
    timed = any(r.t_s is not None for r in reports)
    notes: list[str] = []
    depart = float(times_s[0])
    if not timed:
        notes.append("the recording has no receiver times: each ship's last report is taken as heard at departure")
        last: dict[int, PositionReport] = {}
        for r in reports:
            last[r.mmsi] = r
        by_ship = {m: [replace(r, t_s=depart)] for m, r in last.items()}
        tracks = _in_order(reports)
    else:
        by_ship = _in_order([r for r in reports if r.t_s is not None])
        tracks = by_ship
    times = [r.t_s for r in reports if r.t_s is not None]
    t0, t1 = (min(times), max(times)) if times else (None, None)
    if t1 is not None and depart > t1 + horizon_s:
        notes.append(f"the recording ends {(depart - t1) / 3600:.1f} h before departure, beyond the "
                     f"{horizon_s:.0f} s a ship's course is trusted: no encounter can be judged")
    labels = labels_of(statics)
    enc = planned_encounters(route, times_s, by_ship, labels, horizon_s)
    lanes = lane_crossings(route, tracks, labels)
    return TrafficReport(len(by_ship), len(reports), timed, depart, t0, t1, cpa_m, horizon_s, tuple(enc), tuple(lanes),
                         tuple(notes))


def _in_order(reports: Sequence[PositionReport]) -> dict[int, list[PositionReport]]:
    out: dict[int, list[PositionReport]] = {}
    for r in reports:
        out.setdefault(r.mmsi, []).append(r)
    return out
