"""
The navigable area of a chart for one vessel, as plain geometry.

``N = ((deep DEPARE u deep DRGARE) n coverage - land - obstacles - closed areas) (-) c - buoys``:

* a depth area is deep where DRVAL1 >= draft + under-keel allowance (a missing
  DRVAL1 is not deep); with ``vessel.zoc`` the allowance grows by the depth
  uncertainty of the zone of confidence (``M_QUAL`` ``CATZOC``) it lies in;
* obstacles are every feature :func:`usvmission.charts.rules.obstacles` finds:
  dangers, shoal soundings, structures, land points and lines, and overhead
  obstructions too low for the air draft;
* closed areas are those the area policy closes (entry prohibited, areas to
  be avoided, separation zones, unsurveyed areas by default);
* ``(-) c`` is an inward buffer by the hazard clearance, so the clearance is
  kept from *every* unsafe boundary (land, the safety contour, structures,
  dangers, closed areas), whatever the grid's cell size;
* floating marks are kept clear by the smaller buoy clearance;
* outside M_COVR (CATCOV=1) coverage nothing is navigable.

Areas that are avoided or passed with caution, traffic lanes and zones of
confidence are kept beside the water for the grid's penalties and the route
report. Buffers are taken in metres in a local transverse Mercator frame
whatever the plane of the grid.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.charts.chart import Chart, ChartLayer
from usvmission.charts.rules import (
    ZOC_ACCURACY,
    AreaFeature,
    AreaPolicy,
    Feature,
    Lane,
    floating_marks,
    obstacles,
    special_areas,
    traffic_lanes,
    zoc_zones,
)
from usvmission.errors import OutsideChartError
from usvmission.geo import LocalFrame, metric_frame
from usvmission.vessel import VesselProfile

HAZARD_CLASSES = ("UWTROC", "WRECKS", "OBSTRN")
_MIN_POINT_BUFFER_M = 1.0
#: A LocalFrame's geometry_to_xy: lon/lat geometries (or arrays of them) into the metric plane.
Project = Callable[[Any], Any]
#: Precision (m) of the overlay that joins depth areas of several cells along their seams.
SEAM_GRID_M = 1e-3
#: Gaps narrower than twice this (m) between deep water of two cells along their seam are closed: the cells'
#: edges along a seam are different chords of the same line once projected, which leaves slivers between them.
SEAM_GAP_M = 1.0
#: Segments per quarter circle of the clearance buffers (at 20 m the polygon's chords err by 0.1 m at most,
#: and always outward: see :func:`clear_buffer`).
BUFFER_QUAD_SEGS = 8
#: GEOS simplifies a buffer's input by this share of the distance first (JTS's default simplify factor).
GEOS_SIMPLIFY_FACTOR = 0.01


@dataclass(frozen=True)
class NavigableArea:
    """
    Navigable water in a plane, with the parts it was made from (for pictures and explanations).

    Attributes
    ----------
    water
        Where the vessel may be: every unsafe boundary at least the hazard clearance away.
    deep
        Deep water inside the coverage (the safety contour's safe side), before anything is taken away.
    hazards
        The obstacles in deep water (points and lines grown to 1 m) and the buoys grown by the buoy
        clearance; the hazard clearance is kept from them (``shapely.dwithin(hazards, p, c)``).
    features
        The obstacles and floating marks, each with its rule, in the plane.
    areas
        Areas with special conditions in force, with their policy action.
    lanes
        Traffic-lane parts with their direction of traffic.
    zones
        Zones of confidence ``(CATZOC, polygon)``.
    free
        Deep water less land, dangers, structures and closed areas, before the clearance is taken (floating
        marks have their own clearance and are not taken out).
    """

    frame: LocalFrame
    water: shapely.Geometry
    land: shapely.Geometry
    hazards: shapely.Geometry
    coverage: shapely.Geometry
    deep: shapely.Geometry = shapely.Polygon()
    features: tuple[Feature, ...] = ()
    areas: tuple[AreaFeature, ...] = ()
    lanes: tuple[Lane, ...] = ()
    zones: tuple[tuple[int, shapely.Geometry], ...] = ()
    policy: AreaPolicy = AreaPolicy()
    free: shapely.Geometry = shapely.Polygon()


def _deep(layer: ChartLayer, required_m: float, zoc: tuple[float, float] = (0.0, 0.0)) -> npt.NDArray[np.object_]:
    areas = layer.of_dimension(2)
    drval1 = areas.attribute("DRVAL1")
    fixed, proportional = zoc
    usable = np.nan_to_num(drval1 - (fixed + proportional * np.abs(drval1)), nan=-np.inf)
    return areas.geometries[usable >= required_m]


def _deep_water(chart: Chart, vessel: VesselProfile, to_m: Project, coverage: shapely.Geometry) -> shapely.Geometry:
    deep = _deep_water_of_cells(chart, vessel, to_m, coverage)
    return close_seams(deep, chart.regions, to_m, coverage) if len(chart.regions) > 1 else deep


def close_seams(deep: shapely.Geometry, regions: tuple[shapely.Geometry, ...], to_m: Project,
                coverage: shapely.Geometry) -> shapely.Geometry:
    """
    Deep water with the slivers along quilting seams closed.

    Where two cells meet, each cell's depth areas end on the seam, but once projected their edges are
    different chords of the same line, so a gap of millimetres (up to a fraction of a metre on long edges)
    opens between them; eroded by the clearance it would become a false barrier twice the clearance wide.
    Within :data:`SEAM_GAP_M` of a seam, gaps narrower than twice that are closed (a morphological closing
    of the deep water near the seam only); a real depth contour meeting the seam moves by no more.
    """
    seams_ll = shapely.union_all([shapely.boundary(r) for r in regions])
    seams = to_m(shapely.segmentize(seams_ll, 1e-4))  # ~10 m steps: the projected seam follows its curve
    band = shapely.intersection(shapely.buffer(seams, SEAM_GAP_M, quad_segs=2), coverage)
    if shapely.is_empty(band):
        return deep
    near = shapely.intersection(deep, shapely.buffer(band, 3 * SEAM_GAP_M, quad_segs=2))
    closed = shapely.buffer(shapely.buffer(near, SEAM_GAP_M, quad_segs=2), -SEAM_GAP_M, quad_segs=2)
    patch = _polygonal(shapely.intersection(closed, band))
    return _polygonal(shapely.union(deep, patch)) if not shapely.is_empty(patch) else deep


def _deep_water_of_cells(chart: Chart, vessel: VesselProfile, to_m: Project, coverage: shapely.Geometry) -> shapely.Geometry:
    need = vessel.required_depth_m
    layers = (chart.layer("DEPARE"), chart.layer("DRGARE"))
    # cells quilted together meet along seams: snap-round to 1 mm so no sliver of a gap opens between them
    grid_size = SEAM_GRID_M if len(chart.cells) > 1 else None
    if not vessel.zoc:
        deep = np.concatenate([_deep(layer, need) for layer in layers])
        merged = shapely.union_all(shapely.make_valid(to_m(deep)), grid_size=grid_size)
        return shapely.intersection(merged, coverage, grid_size=grid_size)
    zones = zoc_zones(chart)
    grid_size = SEAM_GRID_M  # the zones meet along seams too
    parts = []
    assessed = shapely.union_all(to_m(np.array([g for _, g in zones], dtype=object))) if zones else shapely.Polygon()
    for category, (fixed, proportional, _) in ZOC_ACCURACY.items():
        where = [g for c, g in zones if c == category]
        region = shapely.union_all(to_m(np.array(where, dtype=object))) if where else shapely.Polygon()
        if category == 6:  # unassessed: where M_QUAL says so and wherever it says nothing
            region = shapely.union_all([region, shapely.difference(coverage, assessed)])
        if shapely.is_empty(region):
            continue
        deep = np.concatenate([_deep(layer, need, (fixed, proportional)) for layer in layers])
        merged = shapely.union_all(shapely.make_valid(to_m(deep)), grid_size=grid_size)
        parts.append(_polygonal(shapely.intersection(merged, _polygonal(region), grid_size=grid_size)))
    if not parts:
        return shapely.Polygon()
    return _polygonal(shapely.intersection(shapely.union_all(parts, grid_size=grid_size), coverage, grid_size=grid_size))


def clear_buffer(geom: Any, distance_m: float, quad_segs: int = BUFFER_QUAD_SEGS) -> Any:
    """
    A buffer whose every point keeps at least ``|distance_m|`` from what it grows from (or erodes).

    GEOS errs toward the input twice: the vertices of a round join lie on the circle, so its chords come
    ``D (1 - cos(pi / 4q))`` nearer, and it first simplifies the input, dropping concavities shallower than
    ``D / 100`` (JTS ``BufferParameters`` simplify factor). The distance ``D`` asked of GEOS is grown so both
    together still keep ``|distance_m|``: ``D = d / (cos(pi / 4q) - 0.01)``, 0.3 m more at 20 m.
    """
    return shapely.buffer(geom, distance_m / (math.cos(math.pi / (4 * quad_segs)) - GEOS_SIMPLIFY_FACTOR),
                          quad_segs=quad_segs)


def _polygonal(geom: shapely.Geometry) -> shapely.Geometry:
    """The areas of a geometry, without the lines and points an overlay can leave along shared edges."""
    parts = shapely.get_parts(geom)
    polys = parts[np.isin(shapely.get_type_id(parts), (3, 6))]
    return shapely.union_all(polys) if polys.size else shapely.Polygon()


def _solid(geoms: npt.NDArray[np.object_], radius_m: float) -> shapely.Geometry:
    """Union of features with points and lines grown to ``radius_m`` (areas as they are)."""
    if not geoms.size:
        return shapely.Polygon()
    dims = shapely.get_dimensions(geoms)
    grown = np.where(dims < 2, shapely.buffer(geoms, radius_m, quad_segs=2), shapely.make_valid(geoms))
    return shapely.union_all(grown)


def _in_plane(features: list[Feature], to_m: Project, clip: shapely.Geometry) -> list[Feature]:
    if not features:
        return []
    geoms = to_m(np.array([f.geometry for f in features], dtype=object))
    near = shapely.intersects(geoms, clip)
    return [replace(f, geometry=g) for f, g, k in zip(features, geoms, near) if k]


def navigable_area(
    chart: Chart,
    vessel: VesselProfile,
    frame: LocalFrame,
    bbox_lonlat: tuple[float, float, float, float] | None = None,
    policy: AreaPolicy = AreaPolicy(),
    when: dt.date | None = None,
) -> NavigableArea:
    """
    Navigable water of ``chart`` for ``vessel``, in the plane of ``frame``.

    Parameters
    ----------
    bbox_lonlat
        Restrict the area to this (west, south, east, north) box.
    policy
        What to do in areas with special conditions.
    when
        The date whose charted periods (DATSTA/DATEND) apply; today by default.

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
    c = vessel.hazard_clearance_m

    clip = shapely.buffer(to_m(coverage_ll), 2 * c + 10.0)
    coverage = to_m(coverage_ll)
    deep = _deep_water(chart, vessel, to_m, coverage)
    land_polys = chart.layer("LNDARE").of_dimension(2).geometries
    land = shapely.intersection(shapely.union_all(shapely.make_valid(to_m(land_polys))), clip)
    found = _in_plane(obstacles(chart, vessel, when), to_m, clip)
    marks = _in_plane(floating_marks(chart, when), to_m, clip)
    areas = [replace(a, geometry=to_m(a.geometry)) for a in special_areas(chart, policy, when)]
    areas = [a for a in areas if shapely.intersects(a.geometry, clip)]
    lanes = [replace(lane, geometry=to_m(lane.geometry)) for lane in traffic_lanes(chart, when)]
    zones = [(cat, to_m(g)) for cat, g in zoc_zones(chart)]

    geoms = np.array([f.geometry for f in found], dtype=object)
    shapely.prepare(deep)
    solid = _solid(geoms[shapely.intersects(deep, geoms)] if geoms.size else geoms, _MIN_POINT_BUFFER_M)
    closed = shapely.union_all([a.geometry for a in areas if a.action == "closed"]) if areas else shapely.Polygon()
    raw = shapely.difference(shapely.difference(shapely.difference(deep, land), solid), closed)
    water = clear_buffer(raw, -c) if c > 0 else raw
    buoy_geoms = np.array([f.geometry for f in marks], dtype=object)
    buoys = (shapely.union_all(clear_buffer(buoy_geoms, max(vessel.buoy_keep_m, _MIN_POINT_BUFFER_M)))
             if buoy_geoms.size else shapely.Polygon())
    water = shapely.make_valid(shapely.difference(water, buoys))
    hazards = shapely.GeometryCollection([g for g in (solid, buoys) if not shapely.is_empty(g)])

    parts = (water, land, hazards, coverage, deep, raw)
    features = tuple(found + marks)
    if frame.kind != "tmerc":
        back = metric.geometry_to_lonlat
        parts = tuple(back(g) for g in parts)
        features = tuple(replace(f, geometry=back(f.geometry)) for f in features)
        areas = [replace(a, geometry=back(a.geometry)) for a in areas]
        lanes = [replace(lane, geometry=back(lane.geometry)) for lane in lanes]
        zones = [(cat, back(g)) for cat, g in zones]
    water, land, hazards, coverage, deep, raw = parts
    return NavigableArea(frame, water, land, hazards, coverage, deep, features, tuple(areas), tuple(lanes),
                         tuple(zones), policy, raw)
