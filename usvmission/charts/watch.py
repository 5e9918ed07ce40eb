"""
A live safety watch: is a vehicle position in the chart's navigable water for a vessel, and if not, why.

Used by ``monitor --chart`` (and the bridge) on every position report; works in a local metric frame with
prepared shapely geometry, so one check is a few point-in-polygon tests.
"""

from __future__ import annotations

import shapely

from usvmission.charts.navigable import navigable_area
from usvmission.charts.reader import Chart
from usvmission.geo import LocalFrame
from usvmission.vessel import VesselProfile


class DangerWatch:
    """
    ``watch(lat, lon)`` -> a warning when the position is not in navigable water, else None.

    Navigable water is the planner's: deep enough for draft + under-keel allowance, off land, and outside
    the hazard clearance of every charted danger.
    """

    def __init__(self, chart: Chart, vessel: VesselProfile) -> None:
        w, s, e, n = chart.bbox()
        self.frame = LocalFrame((w + e) / 2, (s + n) / 2, "tmerc")
        self.vessel = vessel
        area = navigable_area(chart, vessel, self.frame)
        self.water, self.hazards, self.land, self.coverage = area.water, area.hazards, area.land, area.coverage
        for g in (self.water, self.hazards, self.land, self.coverage):
            shapely.prepare(g)

    def __call__(self, lat: float, lon: float) -> str | None:
        x, y = self.frame.to_xy(lon, lat)
        if shapely.contains_xy(self.water, x, y):
            return None
        where = f"{lat:.6f}, {lon:.6f}"
        if not shapely.contains_xy(self.coverage, x, y):
            return f"vehicle at {where} is outside the chart coverage"
        if shapely.contains_xy(self.land, x, y):
            return f"vehicle at {where} is on charted land"
        if shapely.contains_xy(self.hazards, x, y):
            return f"vehicle at {where} is within the {self.vessel.hazard_clearance_m:g} m clearance of a charted danger"
        return f"vehicle at {where} is in charted depth under {self.vessel.required_depth_m:g} m (draft + under-keel)"
