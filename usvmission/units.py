"""Parsing of lengths with units, as the command line and specs write them."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Literal

from usvmission.errors import GridError

_LENGTH = re.compile(r"^\s*([-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?)\s*(m|km|deg|nmi)?\s*$")


@dataclass(frozen=True)
class HexSide:
    """A hex side length, in metres (metric layout) or degrees (the paper's layout)."""

    value: float
    unit: Literal["m", "deg"]

    def __post_init__(self) -> None:
        if not math.isfinite(self.value) or self.value <= 0:
            raise GridError(f"hex side must be a positive length, got {self.value} {self.unit}")

    def __str__(self) -> str:
        return f"{self.value:g} {self.unit}"


def parse_hex_side(text: str | float) -> HexSide:
    """
    Parse ``"50 m"``, ``"0.5 km"`` or ``"0.002 deg"`` into a :class:`HexSide`.

    A number needs its unit: ``15`` could be metres or degrees (a 15-degree hex covers a continent), so it is
    refused with the two readings named. Zero and negative lengths are refused alike.

    Examples
    --------
    >>> parse_hex_side("0.002 deg")
    HexSide(value=0.002, unit='deg')
    >>> parse_hex_side("1 km").value
    1000.0
    """
    match = _LENGTH.match(str(text)) if not isinstance(text, bool) else None
    if match is None:
        raise GridError(f"hex side {text!r} is not a length such as '50 m' or '0.002 deg'")
    value, unit = float(match.group(1)), match.group(2)
    if unit is None:
        raise GridError(f"hex side {text!r} has no unit: write \"{value:g} m\" (metres) or \"{value:g} deg\" (degrees)")
    if unit == "km":
        return HexSide(value * 1000.0, "m")
    if unit == "nmi":
        return HexSide(value * 1852.0, "m")
    return HexSide(value, "deg" if unit == "deg" else "m")


def iso_utc(t_s: float) -> str:
    """Seconds since 1970 as ISO 8601 UTC to the second: ``2026-12-21T14:30:00Z``."""
    import datetime as dt

    return dt.datetime.fromtimestamp(round(t_s), dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
