"""
A tide clock: the height of the water above the chart's sounding datum at any time it covers.

The chart's sounding datum (S-57 ``DSPM_SDAT``: MLLW on NOAA cells, LAT on UKHO ones) must be among the
station's datums (or be the series' datum): heights on one datum are never used as if on another.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from usvmission.charts.chart import CellInfo
from usvmission.errors import TideDatumError, TideError
from usvmission.tide.datum import datum_label, datum_name
from usvmission.tide.source import HeightSeries, TideSource, TideStation
from usvmission.units import iso_utc

FloatArray = npt.NDArray[np.float64]

#: Step (s) at which a window's lowest height is looked for.
STEP_S = 300.0


@dataclass(frozen=True)
class TideClock:
    """Heights above the chart's sounding datum (``datum``) from one source, and above its clearance datum."""

    source: TideSource
    datum: str
    #: How far the sounding datum lies below the source's zero (MSL for a station, its datum for a series).
    offset_m: float
    #: How far the chart's vertical (clearance) datum lies above the sounding datum, if the station gives it.
    clearance_datum_m: float | None = None

    @property
    def name(self) -> str:
        """The station's or series' name."""
        return self.source.name

    @property
    def span_s(self) -> tuple[float, float]:
        """The times heights can be given for."""
        if isinstance(self.source, HeightSeries):
            return float(self.source.times_s[0]), float(self.source.times_s[-1])
        from usvmission.tide.harmonic import VALID_FROM_S, VALID_TO_S

        return VALID_FROM_S, VALID_TO_S

    def heights_m(self, times_s: FloatArray) -> FloatArray:
        """
        Heights above the sounding datum at ``times_s`` (seconds since 1970 UTC).

        Raises
        ------
        TideError
            A time outside the span the source covers.
        """
        t = np.atleast_1d(np.asarray(times_s, dtype=np.float64))
        if isinstance(self.source, HeightSeries):
            lo, hi = self.span_s
            if len(t) and (t.min() < lo or t.max() > hi):
                raise TideError(f"tide file {self.source.path} covers {iso_utc(lo)} .. {iso_utc(hi)}, not "
                                f"{iso_utc(float(t.min()))} .. {iso_utc(float(t.max()))}")
            return np.interp(t, self.source.times_s, self.source.heights_m) + self.offset_m
        from usvmission.tide.harmonic import predict_msl_m

        return predict_msl_m(self.source, t) + self.offset_m

    def lowest_m(self, t0_s: float, t1_s: float) -> tuple[float, float]:
        """The lowest height over ``t0_s`` .. ``t1_s`` and when (sampled every :data:`STEP_S`, ends included)."""
        t = _samples(t0_s, t1_s)
        h = self.heights_m(t)
        k = int(np.argmin(h))
        return float(h[k]), float(t[k])

    def highest_m(self, t0_s: float, t1_s: float) -> float:
        """The highest height over ``t0_s`` .. ``t1_s`` (sampled as :meth:`lowest_m` samples)."""
        return float(self.heights_m(_samples(t0_s, t1_s)).max())


def _samples(t0_s: float, t1_s: float) -> FloatArray:
    return np.linspace(t0_s, t1_s, max(2, int(math.ceil((t1_s - t0_s) / STEP_S)) + 1))


def chart_clock(source: TideSource, cells: Sequence[CellInfo]) -> TideClock:
    """
    The clock of a source on charts: their sounding datum (every cell's ``DSPM_SDAT`` the same) and clearance datum.

    Raises
    ------
    TideDatumError
        A cell does not say its sounding datum, or the cells' datums differ (named), or the source's datum is not it.
    """
    sdat = {c.sounding_datum for c in cells}
    if not cells or 0 in sdat:
        unknown = ", ".join(c.name for c in cells if not c.sounding_datum) or "the chart"
        raise TideDatumError(f"{unknown} does not say its sounding datum (DSPM SDAT): a tide cannot be put on it")
    if len(sdat) > 1:
        raise TideDatumError("the charts' soundings are on different datums (" + ", ".join(
            f"{c.name}: {datum_name(c.sounding_datum)}" for c in cells) + "): use cells of one datum with a tide")
    vdat = {c.vertical_datum for c in cells}
    return tide_clock(source, sdat.pop(), vdat.pop() if len(vdat) == 1 and 0 not in vdat else None)


def tide_clock(source: TideSource, sounding_datum: int, vertical_datum: int | None = None) -> TideClock:
    """
    The clock of a source on a chart whose soundings are on VERDAT ``sounding_datum``.

    Raises
    ------
    TideDatumError
        The chart's datum is not among the station's datums, or not the series' (both named).
    """
    datum = datum_name(sounding_datum)
    if isinstance(source, HeightSeries):
        if source.datum.upper() != datum:
            raise TideDatumError(f"tide file {source.path} gives heights above {source.datum}, the chart's soundings are "
                                 f"on {datum_label(sounding_datum)}")
        return TideClock(source, datum, 0.0)
    station: TideStation = source
    if datum not in station.datums_m:
        given = ", ".join(sorted(station.datums_m)) or "none"
        raise TideDatumError(f"the chart's soundings are on {datum_label(sounding_datum)}, which tide station "
                             f"{station.name!r} ({station.path}) does not give (its datums: {given})")
    offset = station.msl_above_m(datum)
    clearance = None
    vname = datum_name(vertical_datum) if vertical_datum is not None else None
    if vname is not None and vname in station.datums_m:
        clearance = float(station.datums_m[vname]) - float(station.datums_m[datum])
    return TideClock(station, datum, offset, clearance)
