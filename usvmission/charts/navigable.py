"""
The navigable area of a chart for one vessel, as plain geometry.

``N = (deep DEPARE u deep DRGARE) n coverage - LNDARE - buffered hazards``:

* a depth area is deep where DRVAL1 >= draft + under-keel clearance (a missing
  DRVAL1 is not deep);
* rocks, wrecks and obstructions (UWTROC, WRECKS, OBSTRN) are hazards where
  VALSOU is missing or shallower than that; they, and land charted as points
  or lines, are buffered by the hazard clearance;
* outside M_COVR (CATCOV=1) coverage nothing is navigable.

Buffers are taken in metres in a local transverse Mercator frame whatever the
plane of the grid.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.charts.reader import Chart, ChartLayer
from usvmission.errors import OutsideChartError
from usvmission.geo import LocalFrame, metric_frame
from usvmission.vessel import VesselProfile

HAZARD_CLASSES = ("UWTROC", "WRECKS", "OBSTRN")
_MIN_POINT_BUFFER_M = 1.0


@dataclass(frozen=True)
class NavigableArea:
    """Navigable water in a plane, with the parts it was made from (for pictures)."""

    frame: LocalFrame
    water: shapely.Geometry
    land: shapely.Geometry
    hazards: shapely.Geometry
    coverage: shapely.Geometry


def _deep(layer: ChartLayer, required_m: float) -> npt.NDArray[np.object_]:
    areas = layer.of_dimension(2)
    drval1 = areas.attribute("DRVAL1")
    return areas.geometries[np.nan_to_num(drval1, nan=-np.inf) >= required_m]


def _hazards(chart: Chart, vessel: VesselProfile) -> npt.NDArray[np.object_]:
    found = []
    for name in HAZARD_CLASSES:
        layer = chart.layer(name)
        valsou = layer.attribute("VALSOU")
        dangerous = np.isnan(valsou) | (valsou < vessel.required_depth_m)
        found.append(layer.geometries[dangerous])
    land = chart.layer("LNDARE")
    found.append(land.geometries[shapely.get_dimensions(land.geometries) < 2])
    return np.concatenate(found) if found else np.empty(0, dtype=object)


def navigable_area(
    chart: Chart,
    vessel: VesselProfile,
    frame: LocalFrame,
    bbox_lonlat: tuple[float, float, float, float] | None = None,
) -> NavigableArea:
    """
    Navigable water of ``chart`` for ``vessel``, in the plane of ``frame``.

    Parameters
    ----------
    bbox_lonlat
        Restrict the area to this (west, south, east, north) box.

    Raises
    ------
    OutsideChartError
        If the box does not overlap the chart's coverage.
    """
    coverage_ll = chart.coverage()
    if bbox_lonlat is not None:
        box = shapely.box(*bbox_lonlat)
        if not shapely.intersects(box, coverage_ll):
            raise OutsideChartError(f"bbox {bbox_lonlat} lies outside the chart coverage {chart.bbox()}")
        coverage_ll = shapely.intersection(coverage_ll, box)
    cx, cy = shapely.get_coordinates(shapely.centroid(coverage_ll))[0]
    metric = frame if frame.kind == "tmerc" else metric_frame(float(cx), float(cy))
    to_m = metric.geometry_to_xy

    clip = shapely.buffer(to_m(coverage_ll), 2 * vessel.hazard_clearance_m + 10.0)
    coverage = to_m(coverage_ll)
    deep = np.concatenate([_deep(chart.layer("DEPARE"), vessel.required_depth_m), _deep(chart.layer("DRGARE"), vessel.required_depth_m)])
    water = shapely.intersection(shapely.union_all(shapely.make_valid(to_m(deep))), coverage)
    land_polys = chart.layer("LNDARE").of_dimension(2).geometries
    land = shapely.intersection(shapely.union_all(shapely.make_valid(to_m(land_polys))), clip)
    hz = to_m(_hazards(chart, vessel))
    hz = hz[shapely.intersects(hz, clip)] if hz.size else hz
    radius = max(vessel.hazard_clearance_m, _MIN_POINT_BUFFER_M)
    hazards = shapely.union_all(shapely.buffer(hz, radius, quad_segs=4)) if hz.size else shapely.Polygon()
    water = shapely.difference(shapely.difference(water, land), hazards)
    water = shapely.make_valid(water)
    if frame.kind != "tmerc":
        back = metric.geometry_to_lonlat
        return NavigableArea(frame, back(water), back(land), back(hazards), back(coverage))
    return NavigableArea(frame, water, land, hazards, coverage)
