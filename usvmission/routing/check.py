"""
Checking any route against the chart, as an ECDIS route check does (IEC 61174).

:func:`check_route` follows each leg of a polyline over the quilted chart with the planner's own rules
(:mod:`usvmission.charts.rules`, the vessel and the area policy) and returns a :class:`CheckReport`:

* **alarms** (unsafe): crossing land, the safety contour, a danger, a structure, a shoal sounding, an
  overhead obstruction below air draft, a closed area, a traffic lane against its direction, or leaving
  chart coverage; coming within the clearance of any of them;
* **warnings**: areas with special conditions passed (metres inside), zones of confidence coarser than
  the clearance, charts out of date, items the vehicle will not fly as drawn.

Each finding names the S-57 class, the feature's name where charted, the rule, the leg (the item index
its leg ends at), the closest point and the distance. Distances are metres in a transverse Mercator
frame round the route; a leg counts as within a clearance when it is more than ``TOLERANCE_M`` inside it.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
import shapely

from usvmission.charts.chart import Chart
from usvmission.charts.navigable import NavigableArea, navigable_area
from usvmission.charts.rules import ZOC_ACCURACY, ZOC_NAMES, AreaPolicy
from usvmission.errors import OutsideChartError
from usvmission.geo import LocalFrame, geodesic_length_m, metric_frame
from usvmission.routing.sailed import SailParams, sailed_path
from usvmission.vessel import VesselProfile

#: A leg must come this much closer than a clearance to raise an alarm (floating-point rounding and the
#: projection; stated in the report as ``tolerance_m``).
TOLERANCE_M = 0.05
#: Shortest stretch (m) against a traffic lane or outside coverage that raises an alarm.
MIN_STRETCH_M = 1.0
Level = Literal["alarm", "warning"]


@dataclass(frozen=True)
class Finding:
    """One alarm or warning on one leg."""

    level: Level
    object_class: str
    rule: str
    leg: int
    lat_deg: float
    lon_deg: float
    distance_m: float
    name: str = ""
    attributes: dict[str, object] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        """JSON-ready: ``class, name, rule, leg, lat, lon, distance_m`` and the feature's key attributes."""
        return {"level": self.level, "class": self.object_class, "name": self.name, "rule": self.rule,
                "leg": self.leg, "lat": round(self.lat_deg, 7), "lon": round(self.lon_deg, 7),
                "distance_m": round(self.distance_m, 2), "attributes": self.attributes}

    def line(self) -> str:
        """One line for people."""
        if not self.object_class:
            return f"{self.level}: {self.rule}"
        name = f" {self.name!r}" if self.name else ""
        depth = next((self.attributes[k] for k in ("DEPTH", "VALSOU", "DRVAL1") if self.attributes.get(k) is not None), None)
        charted = f", charted depth {float(depth):g} m" if isinstance(depth, (int, float)) and depth == depth else ""
        where = f"leg {self.leg}: " if self.leg > 0 else ""  # leg 0: the whole route (zones of confidence, notes)
        return (f"{self.level}: {where}{self.object_class}{name}: {self.rule} at {self.lat_deg:.6f}, "
                f"{self.lon_deg:.6f} ({self.distance_m:.2f} m away{charted})")


@dataclass(frozen=True)
class CheckReport:
    """The findings of a route check, alarms first."""

    findings: tuple[Finding, ...]
    legs: int
    length_m: float
    frame: LocalFrame
    area: NavigableArea | None
    route_xy: np.ndarray
    point_names: tuple[str, ...] = ()
    sailed_xy: tuple[np.ndarray, ...] = ()  # the tracks the turns were judged on (cutting, overshooting)

    @property
    def alarms(self) -> list[Finding]:
        """The unsafe findings."""
        return [f for f in self.findings if f.level == "alarm"]

    @property
    def warnings(self) -> list[Finding]:
        """The findings to know about."""
        return [f for f in self.findings if f.level == "warning"]

    def as_dict(self) -> dict[str, object]:
        """JSON-ready report."""
        return {"legs": self.legs, "length_m": round(self.length_m, 1), "alarms": [f.as_dict() for f in self.alarms],
                "warnings": [f.as_dict() for f in self.warnings], "safe": not self.alarms, "tolerance_m": TOLERANCE_M}


def _at(frame: LocalFrame, x: float, y: float) -> tuple[float, float]:
    lon, lat = frame.to_lonlat(x, y)
    return float(lat), float(lon)


def _closest(frame: LocalFrame, leg: shapely.LineString, geom: shapely.Geometry) -> tuple[float, float, float]:
    """(lat, lon) of the leg's point closest to ``geom``, and the distance."""
    d = float(shapely.distance(leg, geom))
    if d == 0:
        inside = shapely.intersection(leg, geom)
        x, y = shapely.get_coordinates(inside)[0] if not shapely.is_empty(inside) else shapely.get_coordinates(leg)[0]
    else:
        x, y = shapely.get_coordinates(shapely.shortest_line(leg, geom))[0]
    return (*_at(frame, float(x), float(y)), d)


def check_route(
    chart: Chart,
    vessel: VesselProfile,
    route_latlon: Sequence[tuple[float, float]],
    leg_ids: Sequence[int] | None = None,
    policy: AreaPolicy = AreaPolicy(),
    notes: Sequence[str] = (),
    when: dt.date | None = None,
    area: NavigableArea | None = None,
    sailed: SailParams | None = None,
) -> CheckReport:
    """
    Check a polyline (lat, lon) against the chart for a vessel.

    Parameters
    ----------
    leg_ids
        The item index each leg ends at (default 1, 2, ...).
    notes
        Route-wide warnings to carry (charts out of date, items not flown as drawn).
    area
        The navigable area of this chart, vessel and policy already built in a metric frame round the
        route (the planner's, so a plan is not judged twice over); built here when not given.
    sailed
        How the vehicle flies its waypoints: the turns as it sails them are judged too (alarms the polyline
        has not, named "the turn at WPk as sailed ..."); None judges the polyline only.
    """
    pts = [(float(a), float(b)) for a, b in route_latlon]
    legs = list(leg_ids) if leg_ids is not None else list(range(1, len(pts)))
    names = ("start", *(f"WP{leg}" for leg in legs))  # each point after the first ends the leg of that item
    lats = [p[0] for p in pts]
    lons = [p[1] for p in pts]
    given = area if area is not None and area.frame.kind == "tmerc" else None
    frame = given.frame if given is not None else metric_frame((min(lons) + max(lons)) / 2, (min(lats) + max(lats)) / 2)
    xs, ys = frame.to_xy(lons, lats)
    xy = np.column_stack([xs, ys])
    length = geodesic_length_m(lons, lats)
    c = vessel.hazard_clearance_m
    pad = (3 * c + 1000.0) / 111_320.0
    box = (min(lons) - pad / max(math.cos(math.radians(lats[0])), 0.05), min(lats) - pad,
           max(lons) + pad / max(math.cos(math.radians(lats[0])), 0.05), max(lats) + pad)
    findings: list[Finding] = [Finding("warning", "", n, 0, lats[0], lons[0], 0.0) for n in notes]
    try:
        area = given if given is not None else navigable_area(chart, vessel, frame, box, policy, when)
    except OutsideChartError:
        area = None
    if area is None:
        for k in range(len(pts) - 1):
            findings.append(Finding("alarm", "M_COVR", "outside chart coverage", legs[k], *pts[k], 0.0))
        return CheckReport(tuple(findings), len(pts) - 1, length, frame, None, xy, names)
    judge = _Judge(area, vessel, frame)
    findings += judge.segments(_segments(xy, legs, vessel))
    per_m = judge.per_m
    tracks: tuple[np.ndarray, ...] = ()
    if sailed is not None and len(xy) > 2:
        sailed_tracks = [(r, *sailed_path(xy, replace(sailed, arrived_radius_m=r)))
                         for r in (sailed.arrived_radius_m, SAILED_OFF_M)]
        tracks = tuple(track for _, track, _ in sailed_tracks)
        findings += _as_sailed(judge, xy, legs, vessel, sailed, findings, sailed_tracks)
    for category, name in ZOC_NAMES.items():
        metres, accuracy = per_m.get(name, 0.0), ZOC_ACCURACY[category][2]
        if metres > 0 and accuracy > c:
            findings.append(Finding("warning", "M_QUAL", f"{metres:.0f} m in zone of confidence {name} (positions "
                                    f"+-{accuracy:g} m, coarser than the {c:g} m clearance)", 0, lats[0], lons[0], 0.0,
                                    attributes={"CATZOC": category, "metres": round(metres, 1)}))
    return CheckReport(tuple(merge_findings(findings)), len(pts) - 1, length, frame, area, xy, names, tracks)



class _Judge:
    """The per-segment rules of :func:`check_route` over one navigable area, for the polyline and the sailed path."""

    def __init__(self, area: NavigableArea, vessel: VesselProfile, frame: LocalFrame) -> None:
        self.area, self.vessel, self.frame = area, vessel, frame
        self.shallow = shapely.difference(shapely.difference(area.coverage, area.deep), area.land)
        for g in (area.land, self.shallow, area.coverage):
            shapely.prepare(g)
        self.tree = shapely.STRtree([f.geometry for f in area.features]) if area.features else None
        self.per_m: dict[str, float] = {}

    def segments(self, segs: Sequence[tuple[np.ndarray, int, bool]], route_wide: bool = True) -> list[Finding]:
        """
        The findings of each ``(segment, leg id, near a berth)`` (a segment: two points, or a sailed turn's
        polyline); with ``route_wide`` (the route's own legs, not a sailed turn's stretch), the metres in each ZOC
        counted and the traffic lanes' directions judged.
        """
        area, vessel, frame, shallow, tree, per_m = self.area, self.vessel, self.frame, self.shallow, self.tree, self.per_m
        c = vessel.hazard_clearance_m
        findings: list[Finding] = []
        for seg, leg_id, berth in segs:
            leg = shapely.LineString(seg)
            first = len(findings)
            outside = shapely.difference(leg, area.coverage)
            if shapely.length(outside) > MIN_STRETCH_M:
                lat, lon = _at(frame, *shapely.get_coordinates(outside)[0])
                findings.append(Finding("alarm", "M_COVR", "outside chart coverage", leg_id, lat, lon, 0.0,
                                        attributes={"outside_m": round(float(shapely.length(outside)), 1)}))
            for geom, cls, what in ((area.land, "LNDARE", "land"), (shallow, "DEPARE",
                                    f"the safety contour (charted depth < {vessel.required_depth_m:g} m)")):
                if shapely.is_empty(geom) or not shapely.dwithin(leg, geom, c - TOLERANCE_M):
                    continue
                lat, lon, d = _closest(frame, leg, geom)
                rule = f"crosses {what}" if d == 0 else f"within the {c:g} m clearance of {what}"
                findings.append(Finding("alarm", cls, rule, leg_id, lat, lon, d))
            if tree is not None:
                for idx in tree.query(leg, predicate="dwithin", distance=c):
                    f = area.features[int(idx)]
                    limit = max(vessel.buoy_keep_m if f.rule == "floating mark" else c, 1.0)
                    d = float(shapely.distance(leg, f.geometry))
                    if d >= limit - TOLERANCE_M:
                        continue
                    lat, lon, d = _closest(frame, leg, f.geometry)
                    rule = f"crosses a {f.rule}" if d == 0 else f"within the {limit:g} m clearance of a {f.rule}"
                    findings.append(Finding("alarm", f.object_class, rule, leg_id, lat, lon, d, f.name, dict(f.attributes)))
            for a in area.areas:
                if not shapely.intersects(leg, a.geometry):
                    if a.action == "closed" and shapely.dwithin(leg, a.geometry, c - TOLERANCE_M):
                        lat, lon, d = _closest(frame, leg, a.geometry)
                        findings.append(Finding("alarm", a.object_class, f"within the {c:g} m clearance of a closed area "
                                                f"({a.kind.replace('_', ' ')})", leg_id, lat, lon, d, a.name,
                                                {"RESTRN": a.restrn, "CATREA": a.catrea}))
                    continue
                inside = float(shapely.length(shapely.intersection(leg, a.geometry)))
                lat, lon, _ = _closest(frame, leg, a.geometry)
                attrs: dict[str, object] = {"RESTRN": a.restrn, "CATREA": a.catrea, "inside_m": round(inside, 1),
                                            "action": a.action}
                if a.action == "closed":
                    findings.append(Finding("alarm", a.object_class, f"enters a closed area ({a.kind.replace('_', ' ')})",
                                            leg_id, lat, lon, 0.0, a.name, attrs))
                elif inside > 0:
                    findings.append(Finding("warning", a.object_class, f"passes an area with special conditions "
                                            f"({a.kind.replace('_', ' ')}, {a.action})", leg_id, lat, lon, 0.0, a.name, attrs))
            for lane in (area.lanes if route_wide else ()):
                against, part = lane.against_m(seg)
                if against > MIN_STRETCH_M:
                    lat, lon = _at(frame, *shapely.get_coordinates(part)[0])
                    findings.append(Finding("alarm", "TSSLPT", "runs against the traffic lane", leg_id, lat, lon, 0.0,
                                            lane.name, {"ORIENT": lane.orient_deg, "against_m": round(against, 1)}))
            if berth:  # near a berth the smaller berth clearance is what must be kept: closer than the full one warns
                findings[first:] = [_as_berth(f, vessel) for f in findings[first:]]
            for category, geom in (area.zones if route_wide else ()):
                if shapely.intersects(leg, geom):
                    name = ZOC_NAMES.get(category, str(category))
                    per_m[name] = per_m.get(name, 0.0) + float(shapely.length(shapely.intersection(leg, geom)))
        return findings


#: A sailed track this far from the polyline is judged on its own (a turn that cuts or overshoots the corner).
SAILED_OFF_M = 0.5


def _as_sailed(judge: _Judge, xy: np.ndarray, legs: list[int], vessel: VesselProfile, sailed: SailParams,
               already: Sequence[Finding],
               tracks: Sequence[tuple[float, np.ndarray, np.ndarray]]) -> list[Finding]:
    """
    The findings of the path as sailed that the polyline does not have: at each waypoint the turn as the vehicle
    flies it (:func:`~usvmission.routing.sailed.sailed_path`), once turning from the arrived radius (cutting the
    corner) and once from the waypoint itself (overshooting it), at the vessel's turn radius. A turn that crosses
    a danger (land, the safety contour, a structure, a buoy's circle, a closed area) is an alarm; one that only
    comes within the clearance kept from it is a warning, with how close it comes.
    """
    poly = shapely.linestrings(xy)
    ends = shapely.points(xy[[0, -1]])
    seen = {(f.leg, f.object_class, f.rule) for f in already}
    out: list[Finding] = []
    for switch_m, track, track_legs in tracks:  # (switching distance, track, its leg per point)
        off = shapely.distance(poly, shapely.points(track)) > SAILED_OFF_M
        if vessel.berth_clearance_m is not None:  # at the berths the polyline's own berth rule governs
            off &= shapely.distance(ends[0], shapely.points(track)) > vessel.berth_distance_m
            off &= shapely.distance(ends[1], shapely.points(track)) > vessel.berth_distance_m
        edges = np.flatnonzero(np.diff(np.r_[0, off.astype(np.int8), 0]))
        for i0, i1 in zip(edges[::2], edges[1::2]):
            a, b = max(0, int(i0) - 1), min(len(track), int(i1) + 1)
            if b - a < 2:
                continue
            corner = int(track_legs[a])
            how = (f"the turn at WP{legs[corner - 1]} as sailed (turn radius {sailed.turn_radius_m:g} m, "
                   f"{'from the arrived radius ' + format(switch_m, 'g') + ' m' if switch_m > SAILED_OFF_M else 'from the waypoint'})")
            for f in judge.segments([(track[a:b], legs[corner - 1], False)], route_wide=False):
                key = (f.leg, f.object_class, f.rule)
                if f.level != "alarm" or key in seen:
                    continue
                seen.add(key)
                level: Level = "alarm" if f.distance_m <= TOLERANCE_M else "warning"  # crossing it, or only the margin
                out.append(replace(f, level=level, rule=f"{how} {f.rule}", attributes={**f.attributes, "as_sailed": True}))
    return out


def _segments(xy: np.ndarray, legs: list[int], vessel: VesselProfile) -> list[tuple[np.ndarray, int, bool]]:
    """
    The legs as segments, each with its leg id and whether it lies within the berth distance of the route's
    first or last point (the first and last legs split there) when the vessel has a berth clearance.
    """
    out = [(xy[k : k + 2], legs[k], False) for k in range(len(xy) - 1)]
    if vessel.berth_clearance_m is None or not out:
        return out
    reach = vessel.berth_distance_m

    def split(seg: np.ndarray, leg_id: int, from_start: bool) -> list[tuple[np.ndarray, int, bool]]:
        a, b = (seg[0], seg[1]) if from_start else (seg[1], seg[0])
        length = float(np.hypot(*(b - a)))
        if length <= reach:
            return [(seg, leg_id, True)]
        cut = a + (b - a) * (reach / length)
        near, far = np.array([a, cut]), np.array([cut, b])
        return [(near, leg_id, True), (far, leg_id, False)] if from_start else [(far[::-1], leg_id, False),
                                                                               (near[::-1], leg_id, True)]

    head = split(*out[0][:2], True)
    if len(out) == 1:
        far = [x for x in head if not x[2]]
        tail = split(*far[0][:2], False) if far else []
        return [x for x in head if x[2]] + tail
    return head + out[1:-1] + split(*out[-1][:2], False)


def _as_berth(f: Finding, vessel: VesselProfile) -> Finding:
    """An alarm within the clearance, on a berth segment, that keeps the berth clearance: a warning."""
    b = vessel.berth_clearance_m
    if b is None or f.level != "alarm" or not f.rule.startswith("within the") or f.distance_m < b - TOLERANCE_M:
        return f
    return replace(f, level="warning", rule=f"{f.rule} (near a berth: keeps the {b:g} m berth clearance within "
                                            f"{vessel.berth_distance_m:g} m of the route's end)")


def merge_findings(findings: list[Finding]) -> list[Finding]:
    """
    One alarm per leg, class, name and kind of rule (crossing or within): the closest, with the count; one
    warning per area passed, with the legs and the metres inside summed.
    """
    best: dict[tuple[object, ...], Finding] = {}
    count: dict[tuple[object, ...], int] = {}
    passed: dict[tuple[object, ...], Finding] = {}
    for f in findings:
        if f.level == "warning" and f.rule.startswith("passes"):
            area_key: tuple[object, ...] = (f.object_class, f.name, f.rule, str(f.attributes.get("RESTRN")))
            if area_key in passed:
                old = passed[area_key]
                attrs = dict(old.attributes)
                attrs["inside_m"] = round(float(attrs.get("inside_m", 0.0)) + float(f.attributes.get("inside_m", 0.0)), 1)  # type: ignore[arg-type]
                attrs["legs"] = [*attrs.get("legs", [old.leg]), f.leg]  # type: ignore[misc]
                passed[area_key] = Finding(old.level, old.object_class, old.rule, old.leg, old.lat_deg, old.lon_deg,
                                           old.distance_m, old.name, attrs)
            else:
                passed[area_key] = f
            continue
        key: tuple[object, ...] = (f.level, f.leg, f.object_class, f.name, f.rule.split(" ")[0],
                                   f.rule if not f.object_class else "")
        count[key] = count.get(key, 0) + 1
        if key not in best or f.distance_m < best[key].distance_m:
            best[key] = f
    out = []
    for key, f in best.items():
        if count[key] > 1:
            f = Finding(f.level, f.object_class, f.rule, f.leg, f.lat_deg, f.lon_deg, f.distance_m, f.name,
                        {**f.attributes, "features": count[key]})
        out.append(f)
    out.extend(passed.values())
    out.sort(key=lambda f: (f.level != "alarm", f.leg, f.distance_m))
    return out
