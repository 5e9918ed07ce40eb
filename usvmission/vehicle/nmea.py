"""
NMEA 0183 from a vehicle's MAVLink telemetry, for chart plotters (OpenCPN listens on UDP 10110).

:class:`NmeaFeed` keeps the latest GLOBAL_POSITION_INT, GPS_RAW_INT, ATTITUDE and SYSTEM_TIME and, at most
``rate_hz`` times a second, gives RMC (position, speed and course over ground, date), GGA (fix, satellites,
HDOP, altitude), VTG (course and speed) and HDT (true heading). Given the active route's waypoints it also
gives WPL sentences (one per waypoint) and RTE (the route's waypoint names), every ``route_every_s``.

Sentences follow NMEA 0183 4.x as OpenCPN and ``pynmea2`` read them: ``$`` + talker + type + fields +
``*`` + the XOR checksum of everything between ``$`` and ``*`` in two hex digits + CR LF, at most 82 characters.
Positions are ``ddmm.mmmmm`` / ``dddmm.mmmmm`` with hemisphere letters, speeds in knots (and km/h in VTG).
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

KNOTS_PER_MPS = 3600.0 / 1852.0
#: The longest sentence NMEA 0183 allows, CR LF included.
MAX_SENTENCE = 82


def checksum(body: str) -> str:
    """The XOR of the characters between ``$`` and ``*``, two upper-case hex digits."""
    value = 0
    for ch in body.encode("ascii"):
        value ^= ch
    return f"{value:02X}"


def sentence(body: str) -> str:
    """``$BODY*HH`` with CR LF."""
    return f"${body}*{checksum(body)}\r\n"


def _lat(lat_deg: float) -> str:
    a = abs(lat_deg)
    d = int(a)
    return f"{d:02d}{(a - d) * 60:08.5f},{'N' if lat_deg >= 0 else 'S'}"


def _lon(lon_deg: float) -> str:
    a = abs(lon_deg)
    d = int(a)
    return f"{d:03d}{(a - d) * 60:08.5f},{'E' if lon_deg >= 0 else 'W'}"


def _hms(t: dt.datetime) -> str:
    return f"{t:%H%M%S}.{t.microsecond // 10000:02d}"


@dataclass
class Fix:
    """What the telemetry said last."""

    lat_deg: float = math.nan
    lon_deg: float = math.nan
    alt_m: float = 0.0
    sog_mps: float = 0.0
    cog_deg: float = 0.0
    heading_deg: float = math.nan
    fix_type: int = 0
    satellites: int = 0
    hdop: float = 99.9
    utc: dt.datetime | None = None


class NmeaFeed:
    """
    NMEA sentences from MAVLink telemetry.

    Parameters
    ----------
    waypoints
        The active route as ``(name, lat, lon)``, for WPL and RTE (empty: none).
    rate_hz
        Position sentences per second at most (OpenCPN expects 1-2 Hz).
    route_every_s
        How often the route's WPL and RTE sentences are repeated.
    route_name
        The route's identifier in RTE.
    """

    def __init__(self, waypoints: Sequence[tuple[str, float, float]] = (), rate_hz: float = 1.0,
                 route_every_s: float = 10.0, route_name: str = "usvmission") -> None:
        self.fix = Fix()
        self.waypoints = [(_wpl_name(n), lat, lon) for n, lat, lon in waypoints]
        self.period_s = 1.0 / rate_hz
        self.route_every_s = route_every_s
        self.route_name = _wpl_name(route_name)
        self._next_s = 0.0
        self._route_next_s = 0.0
        self._seen_position = False

    def update(self, msg: Any) -> None:
        """Take one MAVLink message (others are ignored)."""
        kind = msg.get_type()
        f = self.fix
        if kind == "GLOBAL_POSITION_INT":
            if msg.lat == 0 and msg.lon == 0:
                return  # no fix yet
            f.lat_deg, f.lon_deg, f.alt_m = msg.lat / 1e7, msg.lon / 1e7, msg.alt / 1000.0
            vn, ve = msg.vx / 100.0, msg.vy / 100.0
            f.sog_mps = math.hypot(vn, ve)
            if f.sog_mps > 0.05:
                f.cog_deg = math.degrees(math.atan2(ve, vn)) % 360.0
            if msg.hdg != 65535:
                f.heading_deg = msg.hdg / 100.0
            self._seen_position = True
        elif kind == "GPS_RAW_INT":
            f.fix_type, f.satellites = int(msg.fix_type), int(msg.satellites_visible)
            if msg.eph != 65535:
                f.hdop = msg.eph / 100.0
        elif kind == "ATTITUDE":
            f.heading_deg = math.degrees(msg.yaw) % 360.0
        elif kind == "SYSTEM_TIME" and msg.time_unix_usec > 0:
            f.utc = dt.datetime.fromtimestamp(msg.time_unix_usec / 1e6, tz=dt.timezone.utc)

    def due(self, now_s: float) -> list[str]:
        """The sentences to send now (empty until a position is known, and between periods)."""
        out: list[str] = []
        if not self._seen_position or now_s < self._next_s:
            return out
        self._next_s = now_s + self.period_s
        out += self.position_sentences()
        if self.waypoints and now_s >= self._route_next_s:
            self._route_next_s = now_s + self.route_every_s
            out += self.route_sentences()
        return out

    def position_sentences(self) -> list[str]:
        """RMC, GGA, VTG and (when known) HDT for the latest fix."""
        f = self.fix
        utc = f.utc or dt.datetime.now(dt.timezone.utc)
        sog_kn = f.sog_mps * KNOTS_PER_MPS
        valid = "A" if f.fix_type >= 2 or f.fix_type == 0 else "V"  # 0: no GPS_RAW_INT seen, the position counts
        quality = 1 if valid == "A" else 0
        pos = f"{_lat(f.lat_deg)},{_lon(f.lon_deg)}"
        out = [
            sentence(f"GPRMC,{_hms(utc)},{valid},{pos},{sog_kn:.1f},{f.cog_deg:.1f},{utc:%d%m%y},,,{'A' if valid == 'A' else 'N'}"),
            sentence(f"GPGGA,{_hms(utc)},{pos},{quality},{f.satellites:02d},{f.hdop:.1f},{f.alt_m:.1f},M,0.0,M,,"),
            sentence(f"GPVTG,{f.cog_deg:.1f},T,,M,{sog_kn:.1f},N,{f.sog_mps * 3.6:.1f},K,{'A' if valid == 'A' else 'N'}"),
        ]
        if math.isfinite(f.heading_deg):
            out.append(sentence(f"HEHDT,{f.heading_deg:.1f},T"))
        return out

    def route_sentences(self) -> list[str]:
        """WPL for each waypoint, then RTE naming them in order (split to fit 82 characters)."""
        out = [sentence(f"GPWPL,{_lat(lat)},{_lon(lon)},{name}") for name, lat, lon in self.waypoints]
        names = [n for n, _, _ in self.waypoints]
        chunks: list[list[str]] = [[]]
        for name in names:
            trial = ",".join([*chunks[-1], name])
            if chunks[-1] and len(f"$GPRTE,9,9,c,{self.route_name},{trial}*00\r\n") > MAX_SENTENCE:
                chunks.append([name])
            else:
                chunks[-1].append(name)
        for k, chunk in enumerate(chunks, 1):
            out.append(sentence(f"GPRTE,{len(chunks)},{k},c,{self.route_name},{','.join(chunk)}"))
        return out


def _wpl_name(name: str) -> str:
    """A waypoint identifier NMEA can carry: no commas, stars or dollars, at most 10 characters."""
    clean = "".join(ch for ch in name if ch.isalnum() or ch in "-_.")
    return (clean or "WP")[:10]
