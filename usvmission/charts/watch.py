"""
A live safety watch: is a vehicle position in the chart's navigable water for a vessel, and if not, why.

Used by ``monitor --chart`` (and the bridge) on every position report; works in a local metric frame with
prepared shapely geometry, so one check is a few point-in-polygon tests.
"""

from __future__ import annotations

import shapely

from usvmission.charts.chart import Chart
from usvmission.charts.navigable import navigable_area
from usvmission.charts.rules import AreaPolicy
from usvmission.geo import LocalFrame
from usvmission.vessel import VesselProfile


class DangerWatch:
    """
    ``watch(lat, lon)`` -> a warning when the position is not in navigable water, else None.

    Navigable water is the planner's: deep enough for draft + under-keel allowance, off land, and outside
    the hazard clearance of every charted danger.
    """

    def __init__(self, chart: Chart, vessel: VesselProfile, policy: AreaPolicy = AreaPolicy()) -> None:
        w, s, e, n = chart.bbox()
        self.frame = LocalFrame((w + e) / 2, (s + n) / 2, "tmerc")
        self.vessel = vessel
        area = navigable_area(chart, vessel, self.frame, policy=policy)
        self.water, self.hazards, self.land, self.coverage = area.water, area.hazards, area.land, area.coverage
        self.features = area.features
        self.tree = shapely.STRtree([f.geometry for f in area.features])
        for g in (self.water, self.hazards, self.land, self.coverage):
            shapely.prepare(g)
        depare = chart.layer("DEPARE")
        self._depth_areas = depare.geometries
        self._depth_tree = shapely.STRtree(depare.geometries)
        self._drval = (depare.attributes.get("DRVAL1"), depare.attributes.get("DRVAL2"))

    def charted_depth(self, lat: float, lon: float) -> str:
        """
        What is charted at a position, in words ("charted depth 0-2 m", "on charted land", ...); where a buoy is
        within the buoy clearance (and 2 m more, for the position's error), that the vehicle struck it first.
        """
        fx, fy = self.frame.to_xy(lon, lat)
        x, y = float(fx), float(fy)
        point = shapely.Point(x, y)
        reach = self.vessel.buoy_keep_m + 2.0
        buoys = [self.features[int(k)] for k in self.tree.query(point, predicate="dwithin", distance=reach)
                 if self.features[int(k)].rule == "floating mark"]
        if buoys:
            f = min(buoys, key=lambda f: float(shapely.distance(f.geometry, point)))
            d = float(shapely.distance(shapely.centroid(f.geometry), point))
            name = f" {f.name!r}" if f.name else ""
            return f"struck the buoy{name} ({f.object_class}, {d:.0f} m from it); {self._depth_words(x, y, lat, lon)}"
        return self._depth_words(x, y, lat, lon)

    def _depth_words(self, x: float, y: float, lat: float, lon: float) -> str:
        if shapely.contains_xy(self.land, x, y):
            return "on charted land"
        hits = self._depth_tree.query(shapely.Point(lon, lat), predicate="intersects")
        lo, hi = self._drval
        if not hits.size or lo is None:
            return "no depth area charted there"
        k = int(min(hits, key=lambda j: float(lo[int(j)]) if lo[int(j)] == lo[int(j)] else -1e9))
        d1 = float(lo[k])
        d2 = float(hi[k]) if hi is not None else float("nan")
        if d1 != d1:
            return "charted depth unknown (DEPARE without DRVAL1)"
        return f"charted depth {d1:g}-{d2:g} m" if d2 == d2 else f"charted depth from {d1:g} m"

    def reason(self, lat: float, lon: float) -> tuple[str, str] | None:
        """(short, long) reason the position is unsafe, or None; the short one fits a STATUSTEXT (50 characters)."""
        x, y = self.frame.to_xy(lon, lat)
        if shapely.contains_xy(self.water, x, y):
            return None
        where = f"{lat:.6f}, {lon:.6f}"
        clearance, depth = self.vessel.hazard_clearance_m, self.vessel.required_depth_m
        if not shapely.contains_xy(self.coverage, x, y):
            return "usvmission: outside chart coverage", f"vehicle at {where} is outside the chart coverage"
        if shapely.contains_xy(self.land, x, y):
            return "usvmission: ON CHARTED LAND", f"vehicle at {where} is on charted land"
        point = shapely.Point(float(x), float(y))
        near = self.tree.query(point, predicate="dwithin", distance=clearance)
        if near.size:
            f = min((self.features[int(k)] for k in near), key=lambda f: float(shapely.distance(f.geometry, point)))
            return (f"usvmission: within {clearance:g} m of {f.object_class}"[:50],
                    f"vehicle at {where} is within the {clearance:g} m clearance of {f.describe()}")
        hits = self._depth_tree.query(shapely.Point(lon, lat), predicate="intersects")
        lo = self._drval[0]
        here = [float(lo[int(j)]) for j in hits] if lo is not None else []
        if here and all(d == d and d >= depth for d in here):  # deep enough here: the shallows are near, not under
            return (f"usvmission: within {clearance:g} m of shallows"[:50],
                    f"vehicle at {where} is within the {clearance:g} m clearance of the safety contour (charted depth "
                    f"under {depth:g} m nearby; {min(here):g} m here)")
        return (f"usvmission: charted depth < {depth:g} m",
                f"vehicle at {where} is in charted depth under {depth:g} m (draft + under-keel)")

    def __call__(self, lat: float, lon: float) -> str | None:
        found = self.reason(lat, lon)
        return found[1] if found else None

    def short(self, lat: float, lon: float) -> str | None:
        """The STATUSTEXT-sized warning (at most 50 characters), or None."""
        found = self.reason(lat, lon)
        return found[0] if found else None


class CorridorWatch:
    """``watch(lat, lon)`` -> a short warning when the vehicle is more than ``width_m`` off the planned legs."""

    def __init__(self, waypoints_latlon: list[tuple[float, float]], width_m: float) -> None:
        lats = [p[0] for p in waypoints_latlon]
        lons = [p[1] for p in waypoints_latlon]
        self.frame = LocalFrame((min(lons) + max(lons)) / 2, (min(lats) + max(lats)) / 2, "tmerc")
        xs, ys = self.frame.to_xy(lons, lats)
        self.route = shapely.LineString(list(zip(xs, ys))) if len(lats) > 1 else shapely.Point(xs[0], ys[0])
        self.width_m = width_m

    def __call__(self, lat: float, lon: float) -> str | None:
        x, y = self.frame.to_xy(lon, lat)
        off = float(shapely.distance(self.route, shapely.Point(float(x), float(y))))
        return f"usvmission: {off:.0f} m off the planned route" if off > self.width_m else None
