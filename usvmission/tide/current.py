"""
Currents: the water's motion, and the time a boat takes over the ground through it.

A current is a constant vector (``--current 0.8@45``: 0.8 m/s setting toward 045 deg true) or a field from a
CSV of points (``lat,lon,speed_mps,toward_deg`` and, optionally, ``time`` for a field that changes: linear in
time between its snapshots) or from an ocean model's NetCDF (:mod:`usvmission.tide.netcdf`). Between points the current is the inverse-distance mean of the nearest within
:data:`REACH_M`; a place farther than that from every point is not covered, and is refused.

Over the ground a boat steering to hold its track at ``V`` through the water makes ``c_along + sqrt(V^2 -
c_across^2)`` along it, for a current with ``c_along`` along the track and ``c_across`` across it; where the
current across is as strong as the boat, or it makes no way, the leg cannot be sailed.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from usvmission.errors import CurrentError, TideFileError
from usvmission.geo import geodesic_distance_m, geodesic_distances_m
from usvmission.tide.source import parse_time_s
from usvmission.units import iso_utc

FloatArray = npt.NDArray[np.float64]

#: A place farther than this (m) from every point of a current file is not covered by it.
REACH_M = 3000.0
#: Legs are timed in pieces of at most this (m), each with the current at its middle when it is sailed.
PIECE_M = 250.0


@dataclass(frozen=True)
class Current:
    """
    A current: ``(east, north)`` m/s at each of ``lat_deg``/``lon_deg`` (``constant``: the same everywhere), at
    each of ``times_s`` (one snapshot: the same at every time).
    """

    lat_deg: FloatArray
    lon_deg: FloatArray
    #: (snapshots, points) each.
    east_mps: FloatArray
    north_mps: FloatArray
    times_s: FloatArray
    name: str = "constant"
    reach_m: float = REACH_M
    #: One vector everywhere and always (a ``SPEED@TOWARD``), not a field of points.
    constant: bool = False

    def at(self, lat: float, lon: float, t_s: float) -> tuple[float, float]:
        """
        ``(east, north)`` m/s at a place and time.

        Raises
        ------
        CurrentError
            The place is farther than ``reach_m`` from every point, or the time outside the snapshots' span.
        """
        if self.constant:
            return float(self.east_mps.flat[0]), float(self.north_mps.flat[0])
        k = self._snapshot(t_s)
        d = geodesic_distances_m(lon, lat, self.lon_deg, self.lat_deg)
        near = d <= self.reach_m
        if not near.any():
            raise CurrentError(f"the current file {self.name} does not cover {lat:.5f}, {lon:.5f}: its nearest point is "
                               f"{float(d.min()) / 1000:.1f} km away (reach {self.reach_m / 1000:g} km)")
        w = 1.0 / np.maximum(d[near], 1e-3) ** 2  # at a point (within a millimetre): its own value
        east = [float((self.east_mps[i][near] * w).sum() / w.sum()) for i in (k[0], k[1])]
        north = [float((self.north_mps[i][near] * w).sum() / w.sum()) for i in (k[0], k[1])]
        f = k[2]
        return east[0] + f * (east[1] - east[0]), north[0] + f * (north[1] - north[0])

    def _snapshot(self, t_s: float) -> tuple[int, int, float]:
        """The snapshots either side of ``t_s`` and the share of the way from the first to the second."""
        if len(self.times_s) == 1:
            return 0, 0, 0.0
        if not (self.times_s[0] <= t_s <= self.times_s[-1]):
            raise CurrentError(f"the current file {self.name} covers {iso_utc(float(self.times_s[0]))} .. "
                               f"{iso_utc(float(self.times_s[-1]))}, not {iso_utc(t_s)}")
        j = int(np.searchsorted(self.times_s, t_s, side="right"))
        j = min(max(j, 1), len(self.times_s) - 1)
        t0, t1 = float(self.times_s[j - 1]), float(self.times_s[j])
        return j - 1, j, (t_s - t0) / (t1 - t0)


def vector_mps(speed_mps: float, toward_deg: float) -> tuple[float, float]:
    """``(east, north)`` of a current setting toward ``toward_deg`` (true) at ``speed_mps``."""
    a = math.radians(toward_deg)
    return speed_mps * math.sin(a), speed_mps * math.cos(a)


def constant_current(speed_mps: float, toward_deg: float) -> Current:
    """The same current everywhere and always."""
    e, n = vector_mps(speed_mps, toward_deg)
    one = np.zeros(1)
    return Current(one, one, np.array([[e]]), np.array([[n]]), np.zeros(1), f"{speed_mps:g} m/s toward {toward_deg:g} deg",
                   constant=True)


def parse_current(text: str) -> Current:
    """
    ``SPEED@TOWARD`` (m/s, degrees true the water sets toward) or a CSV file of points.

    Raises
    ------
    CurrentError, TideFileError
    """
    speed, sep, toward = text.partition("@")
    if sep:
        try:
            s, t = float(speed), float(toward)
        except ValueError:
            raise CurrentError(f"--current {text!r}: give SPEED_MPS@TOWARD_DEG (e.g. 0.8@45) or a CSV file") from None
        if not (math.isfinite(s) and s >= 0 and math.isfinite(t)):
            raise CurrentError(f"--current {text!r}: the speed must be >= 0 and the direction finite")
        return constant_current(s, t)
    return read_current(text)


#: File endings read as NetCDF (:mod:`usvmission.tide.netcdf`).
NETCDF_SUFFIXES = (".nc", ".nc4", ".cdf", ".netcdf")


def read_current(path: str | Path) -> Current:
    """
    A CSV of ``lat,lon,speed_mps,toward_deg`` rows (and ``time``, ISO 8601 with its zone, for snapshots), or a
    NetCDF field (``.nc``: :func:`~usvmission.tide.netcdf.read_current_netcdf`).

    Raises
    ------
    TideFileError
        Missing, unreadable or malformed (the line named).
    """
    p = Path(path)
    if p.suffix.lower() in NETCDF_SUFFIXES:
        from usvmission.tide.netcdf import read_current_netcdf

        f = read_current_netcdf(p)
        return Current(f.lat_deg, f.lon_deg, f.east_mps, f.north_mps, f.times_s, str(p), f.reach_m)
    try:
        rows = list(csv.DictReader(p.read_text(encoding="utf-8").splitlines()))
    except (OSError, UnicodeDecodeError) as exc:
        raise TideFileError(f"cannot read current file {p}: {getattr(exc, 'strerror', None) or exc}") from None
    need = {"lat", "lon", "speed_mps", "toward_deg"}
    if not rows or not need <= set(rows[0]):
        raise TideFileError(f"current file {p} needs the columns lat, lon, speed_mps, toward_deg (and time, for a "
                            "current that changes), one row a point")
    by_time: dict[float, list[tuple[float, float, float, float]]] = {}
    for k, r in enumerate(rows, 2):
        try:
            t = parse_time_s(r["time"], f"line {k}: time") if r.get("time") else 0.0
            lat, lon, s, d = (float(r[c]) for c in ("lat", "lon", "speed_mps", "toward_deg"))
            if not all(math.isfinite(v) for v in (lat, lon, s, d)) or abs(lat) > 90 or abs(lon) > 180 or s < 0:
                raise ValueError
        except (ValueError, TypeError):
            raise TideFileError(f"current file {p}, line {k}: lat, lon, speed_mps (>= 0) and toward_deg must be "
                                "numbers") from None
        except CurrentError as exc:
            raise TideFileError(f"current file {p}, {exc}") from None
        e, n = vector_mps(s, d)
        by_time.setdefault(t, []).append((lat, lon, e, n))
    times = sorted(by_time)
    places = [(a, b) for a, b, _, _ in by_time[times[0]]]
    if any([(a, b) for a, b, _, _ in by_time[t]] != places for t in times):
        raise TideFileError(f"current file {p}: every time must list the same points in the same order")
    return Current(np.array([a for a, _ in places]), np.array([b for _, b in places]),
                   np.array([[e for _, _, e, _ in by_time[t]] for t in times]),
                   np.array([[n for _, _, _, n in by_time[t]] for t in times]), np.array(times, dtype=np.float64),
                   str(p))


def over_ground_mps(bearing_deg: float, speed_mps: float, east_mps: float, north_mps: float) -> float:
    """
    The speed over the ground along a track of ``bearing_deg`` for a boat holding it at ``speed_mps`` through
    the water in the current ``(east, north)``.

    Raises
    ------
    CurrentError
        The current across the track is as strong as the boat, or the boat makes no way along it.
    """
    a = math.radians(bearing_deg)
    along = east_mps * math.sin(a) + north_mps * math.cos(a)
    across = east_mps * math.cos(a) - north_mps * math.sin(a)
    if across * across >= speed_mps * speed_mps:
        raise CurrentError(f"a current of {math.hypot(east_mps, north_mps):.2f} m/s sets {abs(across):.2f} m/s across a "
                           f"track of {bearing_deg % 360:.0f} deg: the boat ({speed_mps:g} m/s) cannot hold it")
    ground = along + math.sqrt(speed_mps * speed_mps - across * across)
    if ground <= 1e-3:
        raise CurrentError(f"a current of {math.hypot(east_mps, north_mps):.2f} m/s against a track of "
                           f"{bearing_deg % 360:.0f} deg: the boat ({speed_mps:g} m/s) makes no way along it")
    return ground


def sail_times_s(route_latlon: Sequence[tuple[float, float]], depart_s: float, speed_mps: float,
                 current: Current | None = None, holds_s: Mapping[int, float] | None = None,
                 leg_ids: Sequence[int] | None = None) -> list[tuple[float, float]]:
    """
    Each leg's start and end time from ``depart_s`` at ``speed_mps`` through the water, over the ground in
    ``current`` (None: still water); a hold at a leg's end (by leg id) waits there.

    Raises
    ------
    CurrentError
        A leg the current makes unsailable, or a place or time the current file does not cover.
    """
    legs = list(leg_ids) if leg_ids is not None else list(range(1, len(route_latlon)))
    holds = holds_s or {}
    out, t = [], depart_s
    for k, leg in enumerate(legs):
        (la, lo), (lb, lob) = route_latlon[k], route_latlon[k + 1]
        length = float(geodesic_distance_m(lo, la, lob, lb))
        start = t
        if current is None or length == 0:
            t += length / speed_mps
        else:
            bearing = _bearing_deg(la, lo, lb, lob)
            n = max(1, int(math.ceil(length / PIECE_M)))
            for j in range(n):
                f = (j + 0.5) / n
                e, nn = current.at(la + f * (lb - la), lo + f * (lob - lo), t)
                try:
                    t += length / n / over_ground_mps(bearing, speed_mps, e, nn)
                except CurrentError as exc:
                    raise CurrentError(f"leg {leg} (from {la:.5f}, {lo:.5f}): {exc}") from None
        out.append((start, t))
        t += float(holds.get(leg, 0.0))
    return out


def _bearing_deg(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    """Initial great-circle bearing, degrees true."""
    p1, p2, dl = math.radians(lat1), math.radians(lat2), math.radians(lon2 - lon1)
    y = math.sin(dl) * math.cos(p2)
    x = math.cos(p1) * math.sin(p2) - math.sin(p1) * math.cos(p2) * math.cos(dl)
    return math.degrees(math.atan2(y, x)) % 360.0
