"""
Tide sources: a station's harmonic constituents and datums, or a series of heights above a named datum.

A station file is one JSON of the public ``neaps/tide-database`` (NOAA's published harmonics): ``name``,
``type = "reference"``, ``harmonic_constituents`` (``name``, ``amplitude`` in metres, ``phase_UTC`` the
Greenwich phase lag in degrees, ``speed`` in degrees an hour) and ``datums`` (heights in metres above the
station datum: ``MSL``, ``MLLW``, ``LAT`` ...). The constituents predict the water's height about mean sea
level; a datum's height below ``MSL`` moves it onto that datum.

A CSV holds ``time`` (ISO 8601 with its zone), ``height_m`` and ``datum`` (the same datum on every row).
"""

from __future__ import annotations

import csv
import datetime as dt
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt

from usvmission.errors import TideDatumError, TideError, TideFileError

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Constituent:
    """One harmonic constituent of a station."""

    name: str
    amplitude_m: float
    #: Greenwich phase lag (epoch) referred to UTC, degrees.
    phase_deg: float
    speed_deg_per_h: float


@dataclass(frozen=True)
class TideStation:
    """A tide station: where it is, its constituents and its datums (metres above the station datum)."""

    name: str
    station_id: str
    lat_deg: float
    lon_deg: float
    constituents: tuple[Constituent, ...]
    datums_m: Mapping[str, float]
    path: str = ""
    licence: str = ""

    def msl_above_m(self, datum: str) -> float:
        """
        How far mean sea level (the constituents' zero) lies above ``datum``.

        Raises
        ------
        TideDatumError
            The station does not give that datum (or no MSL).
        """
        if "MSL" not in self.datums_m or datum not in self.datums_m:
            given = ", ".join(sorted(k for k in self.datums_m)) or "none"
            raise TideDatumError(f"tide station {self.name!r} ({self.path}) gives no {datum if 'MSL' in self.datums_m else 'MSL'} "
                                 f"among its datums ({given})")
        return float(self.datums_m["MSL"]) - float(self.datums_m[datum])


@dataclass(frozen=True)
class HeightSeries:
    """Heights of the water above ``datum`` at times (seconds since 1970-01-01 UTC, increasing)."""

    times_s: FloatArray
    heights_m: FloatArray
    datum: str
    path: str = ""
    name: str = field(default="")


TideSource = TideStation | HeightSeries


def parse_time_s(text: str, what: str = "time") -> float:
    """
    An ISO 8601 time with its zone (``2026-12-21T14:30Z``, ``...+01:00``) as seconds since 1970 UTC.

    Raises
    ------
    TideError
        Not such a time, or no zone given (a time without one could be any of 24 hours).
    """
    try:
        t = dt.datetime.fromisoformat(text.strip().replace("z", "Z"))
    except ValueError:
        raise TideError(f"{what} {text!r} is not an ISO 8601 time such as 2026-12-21T14:30Z") from None
    if t.tzinfo is None:
        raise TideError(f"{what} {text!r} has no time zone: add Z (UTC) or an offset such as -08:00")
    return t.timestamp()


def read_tide(path: str | Path) -> TideSource:
    """
    Read a tide station (``.json``) or a height series (``.csv``).

    Raises
    ------
    TideFileError
        The file is missing, unreadable, or not a reference station's harmonics or a height series (said how).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise TideFileError(f"cannot read tide file {p}: {getattr(exc, 'strerror', None) or exc}") from None
    if p.suffix.lower() == ".csv":
        return _series(p, text)
    return _station(p, text)


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{where} is {value!r}, not a finite number")
    return float(value)


def _station(p: Path, text: str) -> TideStation:
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise TideFileError(f"tide file {p} is not JSON: {exc.msg} (line {exc.lineno})") from None
    if not isinstance(data, dict):
        raise TideFileError(f"tide file {p} is not a tide station (a JSON object of neaps/tide-database)")
    name = str(data.get("name", p.stem))
    if data.get("type") == "subordinate" or not data.get("harmonic_constituents"):
        ref = (data.get("offsets") or {}).get("reference", "") if isinstance(data.get("offsets"), dict) else ""
        raise TideFileError(f"tide station {name!r} ({p}) has no harmonic constituents" +
                            (f": it is a subordinate station of {ref!r}; give that reference station's file" if ref else ""))
    try:
        constituents = []
        for k, c in enumerate(data["harmonic_constituents"]):
            if not isinstance(c, dict):
                raise ValueError(f"constituent {k + 1} is not an object")
            label = str(c.get("name", f"constituent {k + 1}"))
            amplitude = _number(c.get("amplitude"), f"{label} amplitude")
            speed = _number(c.get("speed"), f"{label} speed")
            phase = _number(c.get("phase_UTC", c.get("phase_GMT")), f"{label} phase_UTC")
            if amplitude < 0 or speed < 0:
                raise ValueError(f"{label} has a negative amplitude or speed")
            constituents.append(Constituent(label, amplitude, phase, speed))
        datums_raw = data.get("datums") or {}
        if not isinstance(datums_raw, dict):
            raise ValueError("datums is not an object")
        datums = {str(k): _number(v, f"datum {k}") for k, v in datums_raw.items() if v is not None}
        lat = _number(data.get("latitude"), "latitude")
        lon = _number(data.get("longitude"), "longitude")
    except ValueError as exc:
        raise TideFileError(f"tide station {name!r} ({p}): {exc}") from None
    licence: dict[str, object] = data["license"] if isinstance(data.get("license"), dict) else {}
    source: dict[str, object] = data["source"] if isinstance(data.get("source"), dict) else {}
    return TideStation(name, str(source.get("id", data.get("id", ""))), lat, lon, tuple(constituents), datums,
                       str(p), str(licence.get("type", "")))


def _series(p: Path, text: str) -> HeightSeries:
    rows = list(csv.DictReader(text.splitlines()))
    need = {"time", "height_m", "datum"}
    if not rows or not need <= set(rows[0]):
        raise TideFileError(f"tide file {p} needs the columns time, height_m and datum (ISO time with its zone, "
                            "metres, the datum's abbreviation such as MLLW), one row a time")
    times, heights = [], []
    datums = {r["datum"].strip() for r in rows}
    if len(datums) != 1:
        raise TideFileError(f"tide file {p} mixes datums ({', '.join(sorted(datums))}): give one")
    for k, r in enumerate(rows, 2):
        try:
            times.append(parse_time_s(r["time"], f"line {k}: time"))
            h = float(r["height_m"])
            if not math.isfinite(h):
                raise ValueError
            heights.append(h)
        except TideError as exc:
            raise TideFileError(f"tide file {p}, {exc}") from None
        except (TypeError, ValueError):
            raise TideFileError(f"tide file {p}, line {k}: height_m {r['height_m']!r} is not a number") from None
    t = np.asarray(times, dtype=np.float64)
    if len(t) < 2 or not np.all(np.diff(t) > 0):
        raise TideFileError(f"tide file {p}: its times must increase, at least two of them")
    return HeightSeries(t, np.asarray(heights, dtype=np.float64), datums.pop(), str(p), p.stem)
