"""
A route judged at the tide it meets: each leg at the predicted height of the water when the boat sails it.

The boat leaves at ``depart_s`` and sails each leg at its cruise speed (holds at waypoints included). Each leg
is judged with the lowest height over the time it is sailed (rounded down to :data:`LEVEL_STEP_M`, so never
deeper than predicted) added to every charted depth, and the highest above the clearance datum taken off
every overhead clearance; legs at one level are judged together (:func:`~usvmission.routing.check.check_route`
with the vessel's ``tide_m``). The lowest under-keel clearance met is reported with where and when.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
import shapely

from usvmission.charts.chart import Chart
from usvmission.charts.rules import AreaPolicy
from usvmission.routing.check import CheckReport, Finding, check_route, merge_findings
from usvmission.routing.sailed import SailParams
from usvmission.tide.clock import TideClock
from usvmission.tide.current import Current, sail_times_s
from usvmission.units import iso_utc
from usvmission.vessel import VesselProfile

#: Tide heights are judged in steps of this (m), rounded down (the lowest water, the deepest requirement).
LEVEL_STEP_M = 0.1
#: The classes whose findings depend on the water's height: depths, soundings, dangers with a depth, clearances.
TIDAL_CLASSES = frozenset({"DEPARE", "DRGARE", "SOUNDG", "OBSTRN", "WRECKS", "UWTROC", "BRIDGE", "CBLOHD", "PIPOHD",
                           "CONVYR"})


@dataclass(frozen=True)
class LegTide:
    """When one leg is sailed and the water it has."""

    leg: int
    start_s: float
    end_s: float
    #: The lowest height above the sounding datum while the leg is sailed, and when.
    lowest_m: float
    lowest_at_s: float
    #: The least charted depth (DEPARE / DRGARE DRVAL1) of the depth areas the leg crosses (NaN: none charted).
    charted_m: float = math.nan
    #: The highest the water stands above the clearance datum while the leg is sailed (None: datum not known).
    above_clearance_m: float | None = None

    def as_dict(self) -> dict[str, object]:
        """JSON-ready."""
        return {"leg": self.leg, "start": iso_utc(self.start_s), "end": iso_utc(self.end_s),
                "lowest_tide_m": round(self.lowest_m, 3), "lowest_at": iso_utc(self.lowest_at_s),
                "least_charted_depth_m": None if math.isnan(self.charted_m) else round(self.charted_m, 2)}


@dataclass(frozen=True)
class TidalReport:
    """A route check at the tide, with each leg's time and water and the least under-keel clearance met."""

    check: CheckReport
    legs: tuple[LegTide, ...]
    clock: TideClock
    depart_s: float
    draft_m: float

    @property
    def arrive_s(self) -> float:
        """When the last leg ends."""
        return self.legs[-1].end_s if self.legs else self.depart_s

    @property
    def least_ukc(self) -> tuple[float, LegTide] | None:
        """The least under-keel clearance met (charted depth + tide - draft) and the leg, where depths are charted."""
        met = [(leg.charted_m + leg.lowest_m - self.draft_m, leg) for leg in self.legs if not math.isnan(leg.charted_m)]
        return min(met, key=lambda m: m[0]) if met else None

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: the tide used, the least under-keel clearance and each leg's times and water."""
        least = self.least_ukc
        return {"station": self.clock.name, "datum": self.clock.datum, "source": getattr(self.clock.source, "path", ""),
                "depart": iso_utc(self.depart_s), "arrive": iso_utc(self.arrive_s),
                "least_under_keel_m": None if least is None else {
                    "ukc_m": round(least[0], 2), "leg": least[1].leg, "at": iso_utc(least[1].lowest_at_s),
                    "charted_depth_m": round(least[1].charted_m, 2), "tide_m": round(least[1].lowest_m, 2)},
                "legs": [leg.as_dict() for leg in self.legs]}


def leg_times_s(route_latlon: Sequence[tuple[float, float]], depart_s: float, speed_mps: float,
                holds_s: Mapping[int, float] | None = None, leg_ids: Sequence[int] | None = None,
                current: Current | None = None) -> list[tuple[float, float]]:
    """
    Each leg's start and end time at ``speed_mps`` through the water from ``depart_s``, over the ground in
    ``current`` (:func:`~usvmission.tide.current.sail_times_s`); a hold at a leg's end (by leg id) waits there.
    """
    return sail_times_s(route_latlon, depart_s, speed_mps, current, holds_s, leg_ids)


def levels(water_m: float, clearance_loss_m: float = 0.0) -> tuple[float, float]:
    """
    The level a height is judged at, rounded down to :data:`LEVEL_STEP_M` (never more water than predicted), and
    the clearance loss rounded up (never more room overhead).
    """
    return (round(math.floor(water_m / LEVEL_STEP_M + 1e-9) * LEVEL_STEP_M, 3),
            round(math.ceil(max(0.0, clearance_loss_m) / LEVEL_STEP_M - 1e-9) * LEVEL_STEP_M, 3))


class TidalJudge:
    """
    One route judged at tide levels: each level's check made once (a window of departures meets few levels).

    ``level_m`` is rounded down to :data:`LEVEL_STEP_M` and the clearance loss up, so a level is never judged
    with more water under the keel or more room overhead than predicted.
    """

    def __init__(self, chart: Chart, vessel: VesselProfile, route_latlon: Sequence[tuple[float, float]], clock: TideClock,
                 leg_ids: Sequence[int] | None = None, policy: AreaPolicy = AreaPolicy(), notes: Sequence[str] = (),
                 sailed: SailParams | None = None, holds_s: Mapping[int, float] | None = None,
                 current: Current | None = None) -> None:
        self.chart, self.vessel, self.clock, self.policy, self.notes, self.sailed = chart, vessel, clock, policy, notes, sailed
        self.current = current
        self.pts = [(float(a), float(b)) for a, b in route_latlon]
        self.legs = list(leg_ids) if leg_ids is not None else list(range(1, len(self.pts)))
        self.holds = dict(holds_s or {})
        self.depths = _least_depths(chart, self.pts)
        self._reports: dict[tuple[float, float], CheckReport] = {}

    def level(self, level_m: float, clearance_loss_m: float = 0.0) -> CheckReport:
        """The route's check with ``level_m`` of tide on every charted depth (cached by level)."""
        key = levels(level_m, clearance_loss_m)
        if key not in self._reports:
            v = replace(self.vessel, tide_m=key[0], tide_above_clearance_datum_m=key[1])
            self._reports[key] = check_route(self.chart, v, self.pts, self.legs, self.policy, self.notes, sailed=self.sailed)
        return self._reports[key]

    def leg_tides(self, depart_s: float) -> tuple[LegTide, ...]:
        """Each leg's times and water for a departure at ``depart_s``."""
        times = leg_times_s(self.pts, depart_s, self.vessel.cruise_speed_mps, self.holds, self.legs, self.current)
        self.clock.heights_m(np.array([times[0][0], times[-1][1]]))  # a voyage outside the source's span: refused
        clock = self.clock
        out = []
        for leg, (t0, t1), depth in zip(self.legs, times, self.depths):
            low, at = clock.lowest_m(t0, t1)
            above = None if clock.clearance_datum_m is None else clock.highest_m(t0, t1) - clock.clearance_datum_m
            out.append(LegTide(leg, t0, t1, low, at, depth, above))
        return tuple(out)

    def judge(self, depart_s: float) -> TidalReport:
        """The route sailed from ``depart_s``: each leg's findings at the level of its own water."""
        tides = self.leg_tides(depart_s)
        findings: list[Finding] = []
        first: CheckReport | None = None
        for lt in tides:
            report = self.level(lt.lowest_m, lt.above_clearance_m or 0.0)
            if first is None:
                first = report
                findings += [f for f in report.findings if f.leg == 0]  # route-wide notes and zones, once
            level = levels(lt.lowest_m)[0]
            then = f" at the tide then ({level:+.1f} m on {self.clock.datum}, {iso_utc(lt.lowest_at_s)})"
            findings += [replace(f, rule=f.rule + (then if f.object_class in TIDAL_CLASSES else ""),
                                 attributes={**f.attributes, "tide_m": round(level, 2), "at": iso_utc(lt.lowest_at_s)})
                         for f in report.findings if f.leg == lt.leg]
        assert first is not None
        return TidalReport(replace(first, findings=tuple(merge_findings(findings))), tides, self.clock, depart_s, self.vessel.draft_m)

    def window(self, from_s: float, to_s: float, step_s: float = 600.0,
               progress: Callable[[str, int, int], None] | None = None) -> list[tuple[float, bool]]:
        """Each departure from ``from_s`` to ``to_s`` every ``step_s``: whether the route is then free of alarms."""
        n = int(math.floor((to_s - from_s) / step_s + 1e-9)) + 1
        out = []
        for k in range(n):
            out.append((from_s + k * step_s, not self.judge(from_s + k * step_s).check.alarms))
            if progress:
                progress("departures", k + 1, n)
        return out


def tidal_check(chart: Chart, vessel: VesselProfile, route_latlon: Sequence[tuple[float, float]], clock: TideClock,
                depart_s: float, leg_ids: Sequence[int] | None = None, policy: AreaPolicy = AreaPolicy(),
                notes: Sequence[str] = (), sailed: SailParams | None = None,
                holds_s: Mapping[int, float] | None = None, current: Current | None = None) -> TidalReport:
    """
    :func:`~usvmission.routing.check.check_route` with each leg judged at the tide when it is sailed.

    Findings on a leg carry the tide they were judged at (``tide_m`` above the datum, ``at`` its time).

    Raises
    ------
    TideError
        The voyage runs outside the span the tide source covers.
    """
    return TidalJudge(chart, vessel, route_latlon, clock, leg_ids, policy, notes, sailed, holds_s, current).judge(depart_s)


def tide_vessel(vessel: VesselProfile, clock: TideClock, t0_s: float, t1_s: float) -> VesselProfile:
    """
    The vessel with the water of a voyage from ``t0_s`` to ``t1_s`` on every charted depth: its lowest (rounded
    down to :data:`LEVEL_STEP_M`) added to each depth, its highest above the clearance datum (rounded up) taken
    off each overhead clearance. What a route planned over the whole voyage may assume anywhere along it.

    Raises
    ------
    TideError
        The voyage runs outside the span the tide source covers.
    """
    low, _ = clock.lowest_m(t0_s, t1_s)
    loss = 0.0 if clock.clearance_datum_m is None else max(0.0, clock.highest_m(t0_s, t1_s) - clock.clearance_datum_m)
    tide_m, loss_m = levels(low, loss)
    return replace(vessel, tide_m=tide_m, tide_above_clearance_datum_m=loss_m)


def voyage_tide(clock: TideClock, depart_s: float, span_s: float, duration_s: float,
                vessel: VesselProfile) -> dict[str, object]:
    """A report's ``tide`` for a route planned with :func:`tide_vessel`: the station, the voyage, the water added."""
    low, at = clock.lowest_m(depart_s, depart_s + span_s)
    return {"station": clock.name, "datum": clock.datum, "source": getattr(clock.source, "path", ""),
            "depart": iso_utc(depart_s), "arrive": iso_utc(depart_s + duration_s),
            "assumed_until": iso_utc(depart_s + span_s), "lowest_tide_m": round(low, 3), "lowest_at": iso_utc(at),
            "tide_m_added": vessel.tide_m, "clearance_loss_m": vessel.tide_above_clearance_datum_m}


def spans(window: Sequence[tuple[float, bool]]) -> list[tuple[float, float]]:
    """The runs of safe departures in a window, as (first, last) departure times."""
    out: list[tuple[float, float]] = []
    start: float | None = None
    prev = 0.0
    for t, ok in window:
        if ok and start is None:
            start = t
        if not ok and start is not None:
            out.append((start, prev))
            start = None
        prev = t
    if start is not None:
        out.append((start, prev))
    return out


def _least_depths(chart: Chart, pts: Sequence[tuple[float, float]]) -> list[float]:
    """Per leg, the least DRVAL1 of the depth areas (DEPARE, DRGARE) it crosses; NaN where none is charted."""
    legs = np.array([shapely.LineString([(a[1], a[0]), (b[1], b[0])]) for a, b in zip(pts[:-1], pts[1:])], dtype=object)
    out = np.full(len(legs), np.inf)
    for name in ("DEPARE", "DRGARE"):
        layer = chart.layer(name)
        if not len(layer):
            continue
        tree = shapely.STRtree(layer.geometries)
        leg_idx, area_idx = tree.query(legs, predicate="intersects")
        drval = layer.attribute("DRVAL1")[area_idx]
        ok = np.isfinite(drval)
        np.minimum.at(out, leg_idx[ok], drval[ok])
    return [float(v) if np.isfinite(v) else math.nan for v in out]
