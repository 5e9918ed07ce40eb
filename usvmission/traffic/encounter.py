"""
Our boat against other ships: live CPA/TCPA of every target, the encounters a planned route would have with
recorded traffic, and where the route crosses the tracks ships were recorded on (the traffic lanes).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely

from usvmission.geo import LocalFrame, metric_frame
from usvmission.traffic.cpa import cpa_tcpa, straight_track, timeline_cpa
from usvmission.traffic.targets import STALE_S, PositionReport, Target

#: Crossings of recorded tracks closer than this along the route are one lane crossing.
LANE_GAP_M = 500.0
#: A recorded track is broken where a ship moved faster than this between two reports (a bad position).
TRACK_JUMP_MPS = 30.0
#: In a recording without times, a ship that moved farther than this between two of its reports starts a new track.
UNTIMED_JUMP_M = 2000.0


@dataclass(frozen=True)
class OwnShip:
    """Our boat now: where, its velocity over the ground (east, north) and the time."""

    lat_deg: float
    lon_deg: float
    ve_mps: float
    vn_mps: float
    t_s: float


@dataclass(frozen=True)
class Encounter:
    """
    A target's closest approach to our boat.

    ``basis`` is ``"course"`` (both holding course and speed), ``"route"`` (our boat on its remaining or
    planned route) or ``"recorded"`` (the target on its recorded track, then projected).
    """

    mmsi: int
    label: str
    cpa_m: float
    tcpa_s: float
    at_s: float
    lat_deg: float
    lon_deg: float
    basis: str

    def alarm(self, cpa_m: float, tcpa_s: float) -> bool:
        """Closer than ``cpa_m`` at a time from now to ``tcpa_s`` ahead."""
        return self.cpa_m < cpa_m and 0.0 <= self.tcpa_s <= tcpa_s

    def short(self) -> str:
        """A STATUSTEXT (at most 50 characters): ``AIS 366123456 CPA 120m in 95s``."""
        name = self.label.split(" (")[0] if " (" in self.label else str(self.mmsi)
        return f"AIS {name[:20]} CPA {self.cpa_m:.0f}m in {max(0.0, self.tcpa_s):.0f}s"[:50]

    def as_dict(self) -> dict[str, object]:
        return {"mmsi": self.mmsi, "target": self.label, "cpa_m": round(self.cpa_m, 1), "tcpa_s": round(self.tcpa_s, 1),
                "lat": round(self.lat_deg, 7), "lon": round(self.lon_deg, 7), "basis": self.basis}


def _where(report: PositionReport, t_s: float, frame_lon: float, frame_lat: float) -> tuple[float, float, float, float]:
    """A report dead-reckoned to ``t_s``: (x, y, ve, vn) in the frame."""
    frame = metric_frame(frame_lon, frame_lat)
    x, y = frame.to_xy([report.lon_deg], [report.lat_deg])
    ve, vn = report.velocity_en_mps()
    dt = t_s - report.t_s if report.t_s is not None else 0.0
    return float(x[0]) + ve * dt, float(y[0]) + vn * dt, ve, vn


def live_encounters(own: OwnShip, targets: Sequence[Target], route: Sequence[tuple[float, float]] = (),
                    speed_mps: float = 0.0, horizon_s: float = 900.0) -> list[Encounter]:
    """
    Every target's CPA/TCPA with our boat, on its own course and speed and, given ``route`` (the waypoints
    still to sail, lat/lon) and ``speed_mps``, along that route; the closer of the two a target.

    A target's position is dead-reckoned from its report to ``own.t_s`` (a report without a time is taken as
    heard now).
    """
    frame = metric_frame(own.lon_deg, own.lat_deg)
    timeline = None
    if route and speed_mps > 0:
        lat = [own.lat_deg, *(p[0] for p in route)]
        lon = [own.lon_deg, *(p[1] for p in route)]
        x, y = frame.to_xy(lon, lat)
        seg = np.hypot(np.diff(x), np.diff(y))
        timeline = (own.t_s + np.concatenate([[0.0], np.cumsum(seg) / speed_mps]), x, y)
    out = []
    for tgt in targets:
        rep = tgt.last
        tx, ty, ve, vn = _where(rep, own.t_s, own.lon_deg, own.lat_deg)
        cpa, tcpa = cpa_tcpa(tx, ty, ve - own.ve_mps, vn - own.vn_mps)
        best = Encounter(tgt.mmsi, tgt.label, float(cpa), float(tcpa), own.t_s + float(tcpa), *_lat_lon(
            frame, tx + ve * max(0.0, float(tcpa)), ty + vn * max(0.0, float(tcpa))), "course")
        if timeline is not None:
            a = timeline_cpa(timeline, straight_track(own.t_s, (tx, ty), (ve, vn), own.t_s + horizon_s))
            if a is not None and a.distance_m < best.cpa_m:
                best = Encounter(tgt.mmsi, tgt.label, a.distance_m, a.time_s - own.t_s, a.time_s,
                                 *_lat_lon(frame, *a.other_xy_m), "route")
        out.append(best)
    return sorted(out, key=lambda e: (e.cpa_m, e.tcpa_s))


def _lat_lon(frame: LocalFrame, x: float, y: float) -> tuple[float, float]:
    lon, lat = frame.to_lonlat([x], [y])
    return float(lat[0]), float(lon[0])


def target_timeline(reports: Sequence[PositionReport], frame_lon: float, frame_lat: float,
                    horizon_s: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    A target's timed track from its recorded reports (in time order), then dead-reckoned ``horizon_s`` beyond the
    last from its course and speed. Reports without times are not a track: the last one alone, projected.
    """
    frame = metric_frame(frame_lon, frame_lat)
    timed = sorted((r for r in reports if r.t_s is not None), key=lambda r: r.t_s or 0.0)
    if not timed:
        return np.array([]), np.array([]), np.array([])
    x, y = frame.to_xy([r.lon_deg for r in timed], [r.lat_deg for r in timed])
    t = np.array([r.t_s for r in timed], dtype=np.float64)
    keep = np.concatenate([[True], np.diff(t) > 0])  # one position a time
    t, x, y = t[keep], x[keep], y[keep]
    last = [r for r, k in zip(timed, keep) if k][-1]
    ve, vn = last.velocity_en_mps()
    return (np.append(t, t[-1] + horizon_s), np.append(x, x[-1] + ve * horizon_s), np.append(y, y[-1] + vn * horizon_s))


def planned_encounters(route: Sequence[tuple[float, float]], times_s: Sequence[float],
                       reports: dict[int, list[PositionReport]], labels: dict[int, str],
                       horizon_s: float) -> list[Encounter]:
    """
    The closest approach of every recorded target to our boat on its planned route at the planned times.

    Parameters
    ----------
    route, times_s
        The route's vertices (lat, lon) and the time our boat is at each.
    reports
        Each target's position reports, with receiver times.
    labels
        Each target's name for the report.
    horizon_s
        How far beyond its last report a target's course and speed are trusted.
    """
    lat0, lon0 = route[0]
    frame = metric_frame(lon0, lat0)
    x, y = frame.to_xy([p[1] for p in route], [p[0] for p in route])
    own = (np.asarray(times_s, dtype=np.float64), x, y)
    out = []
    for mmsi, reps in reports.items():
        tl = target_timeline(reps, lon0, lat0, horizon_s)
        a = timeline_cpa(own, tl)
        if a is None:
            continue
        lat, lon = _lat_lon(frame, *a.other_xy_m)
        out.append(Encounter(mmsi, labels.get(mmsi, str(mmsi)), a.distance_m, a.time_s - float(times_s[0]), a.time_s,
                             lat, lon, "recorded"))
    return sorted(out, key=lambda e: (e.cpa_m, e.at_s))


@dataclass(frozen=True)
class LaneCrossing:
    """Where the route crosses the recorded tracks of ships: a traffic lane."""

    lat_deg: float
    lon_deg: float
    along_m: float
    ships: tuple[str, ...]
    courses_deg: tuple[float, ...]

    def as_dict(self) -> dict[str, object]:
        return {"lat": round(self.lat_deg, 7), "lon": round(self.lon_deg, 7), "along_m": round(self.along_m, 1),
                "ships": list(self.ships), "courses_deg": [round(c, 1) for c in self.courses_deg]}


def recorded_tracks(reports: Sequence[PositionReport], frame: LocalFrame) -> list[tuple[np.ndarray, np.ndarray]]:
    """
    A target's reports as track pieces ``(xs, ys)`` in ``frame``, broken at a silence longer than
    :data:`~usvmission.traffic.targets.STALE_S` or an impossible jump. Timed reports go in time order; a
    recording without times keeps the order of its lines, and breaks only where a ship jumped more than
    :data:`UNTIMED_JUMP_M`.
    """
    timed = [r for r in reports if r.t_s is not None]
    ordered = sorted(timed, key=lambda r: r.t_s or 0.0) if timed else list(reports)
    if len(ordered) < 2:
        return []
    x, y = frame.to_xy([r.lon_deg for r in ordered], [r.lat_deg for r in ordered])
    gap = np.hypot(np.diff(x), np.diff(y))
    if timed:
        dt = np.diff([r.t_s or 0.0 for r in ordered])
        joined = (dt <= STALE_S) & (gap <= TRACK_JUMP_MPS * np.maximum(dt, 1.0))
    else:
        joined = gap <= UNTIMED_JUMP_M
    cuts = np.flatnonzero(~joined) + 1
    out = []
    for idx in np.split(np.arange(len(ordered)), cuts):
        if idx.size < 2:
            continue
        keep = np.concatenate([[True], np.hypot(np.diff(x[idx]), np.diff(y[idx])) > 0])
        if keep.sum() >= 2:
            out.append((x[idx][keep], y[idx][keep]))
    return out


def lane_crossings(route: Sequence[tuple[float, float]], reports: dict[int, list[PositionReport]],
                   labels: dict[int, str]) -> list[LaneCrossing]:
    """Where the route (lat, lon) crosses ships' recorded tracks, crossings within :data:`LANE_GAP_M` along the route
    joined."""
    lat0, lon0 = route[0]
    frame = metric_frame(lon0, lat0)
    rx, ry = frame.to_xy([p[1] for p in route], [p[0] for p in route])
    line = shapely.LineString(np.column_stack([rx, ry]))
    hits: list[tuple[float, float, float, str, float]] = []
    for mmsi, reps in reports.items():
        for tx, ty in recorded_tracks(reps, frame):
            track = shapely.LineString(np.column_stack([tx, ty]))
            if not line.intersects(track):
                continue
            segs = shapely.linestrings(np.stack([np.column_stack([tx[:-1], ty[:-1]]), np.column_stack([tx[1:], ty[1:]])],
                                                axis=1))
            for k in np.flatnonzero(shapely.intersects(segs, line)):
                cross = line.intersection(segs[k])
                for pt in getattr(cross, "geoms", [cross]):
                    if pt.is_empty or pt.geom_type != "Point":
                        continue
                    course = math.degrees(math.atan2(tx[k + 1] - tx[k], ty[k + 1] - ty[k])) % 360
                    hits.append((line.project(pt), pt.x, pt.y, labels.get(mmsi, str(mmsi)), course))
    hits.sort()
    out: list[LaneCrossing] = []
    group: list[tuple[float, float, float, str, float]] = []

    def close() -> None:
        if group:
            xs, ys = np.mean([g[1] for g in group]), np.mean([g[2] for g in group])
            lat, lon = _lat_lon(frame, float(xs), float(ys))
            out.append(LaneCrossing(lat, lon, float(np.mean([g[0] for g in group])),
                                    tuple(dict.fromkeys(g[3] for g in group)), tuple(g[4] for g in group)))

    for h in hits:
        if group and h[0] - group[-1][0] > LANE_GAP_M:
            close()
            group = []
        group.append(h)
    close()
    return out
