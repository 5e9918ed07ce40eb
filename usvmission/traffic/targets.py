"""
AIS targets as a receiver sees them: each ship's last position, course, speed and static data, its recorded
track, and the rule that drops a target not heard from for a while.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

#: A target not heard from for this long is dropped. ITU-R M.1371 has a Class A ship at anchor, and a Class B
#: ship under 2 knots, report every 3 minutes: two reports missed in a row.
STALE_S = 360.0
#: A recorded track keeps at most this many positions a target (the newest).
TRACK_POINTS = 2000


@dataclass(frozen=True)
class PositionReport:
    """
    One AIS position report (message types 1-3, 18, 19, 27), in SI units.

    ``t_s`` is the receiver's time of the report (POSIX seconds), or None when the recording has no times;
    ``sog_mps``/``cog_deg`` are None when the ship sent "not available".
    """

    mmsi: int
    t_s: float | None
    lat_deg: float
    lon_deg: float
    sog_mps: float | None = None
    cog_deg: float | None = None
    heading_deg: float | None = None
    msg_type: int = 1

    def velocity_en_mps(self) -> tuple[float, float]:
        """Its velocity over the ground (east, north); zero when course or speed is not available."""
        if self.sog_mps is None or self.cog_deg is None:
            return 0.0, 0.0
        c = math.radians(self.cog_deg)
        return self.sog_mps * math.sin(c), self.sog_mps * math.cos(c)

    @property
    def moving(self) -> bool:
        """Course and speed known and the speed above half a knot."""
        return self.sog_mps is not None and self.cog_deg is not None and self.sog_mps > 0.25


@dataclass(frozen=True)
class StaticData:
    """A ship's static and voyage data (message types 5, 24; 19 carries it too)."""

    mmsi: int
    name: str = ""
    ship_type: int | None = None
    length_m: float | None = None
    beam_m: float | None = None
    callsign: str = ""


@dataclass
class Target:
    """One ship: its newest report, its static data, and its track as recorded."""

    mmsi: int
    last: PositionReport
    heard_s: float
    static: StaticData | None = None
    track: list[tuple[float | None, float, float]] = field(default_factory=list)

    @property
    def label(self) -> str:
        """``NAME (MMSI)``, or the MMSI alone when its name was not heard."""
        name = self.static.name.strip() if self.static else ""
        return f"{name} ({self.mmsi})" if name else str(self.mmsi)


class TargetTable:
    """
    The targets heard, by MMSI.

    Parameters
    ----------
    stale_s
        A target not heard from for this long (by the clock given to :meth:`prune`) is dropped.
    """

    def __init__(self, stale_s: float = STALE_S) -> None:
        self.stale_s = stale_s
        self.targets: dict[int, Target] = {}
        self.statics: dict[int, StaticData] = {}

    def update(self, report: PositionReport, heard_s: float) -> Target:
        """Take a position report heard at ``heard_s``; a report older than the target's newest is recorded in its
        track only."""
        tgt = self.targets.get(report.mmsi)
        if tgt is None:
            tgt = self.targets[report.mmsi] = Target(report.mmsi, report, heard_s, self.statics.get(report.mmsi))
        elif report.t_s is None or tgt.last.t_s is None or report.t_s >= tgt.last.t_s:
            tgt.last, tgt.heard_s = report, heard_s
        tgt.track.append((report.t_s, report.lat_deg, report.lon_deg))
        if len(tgt.track) > TRACK_POINTS:
            del tgt.track[: len(tgt.track) - TRACK_POINTS]
        return tgt

    def add_static(self, static: StaticData) -> None:
        """Take static data; fields it lacks keep what an earlier message gave (type 24 comes in two parts)."""
        old = self.statics.get(static.mmsi)
        if old is not None:
            static = replace(old, **{k: v for k, v in static.__dict__.items() if v not in (None, "")})
        self.statics[static.mmsi] = static
        if static.mmsi in self.targets:
            self.targets[static.mmsi].static = static

    def prune(self, now_s: float) -> list[Target]:
        """Drop the targets not heard from within ``stale_s`` of ``now_s``; the ones dropped."""
        gone = [t for t in self.targets.values() if now_s - t.heard_s > self.stale_s]
        for t in gone:
            del self.targets[t.mmsi]
        return gone

    def __len__(self) -> int:
        return len(self.targets)
