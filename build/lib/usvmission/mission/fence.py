"""
Geofence and rally points from the chart around a route.

* one inclusion polygon: the operating area, the route buffered by
  ``fence_margin_m`` and simplified;
* exclusion polygons: the unnavigable parts (land, shallows, hazard
  clearances) inside the operating area, nearest the route first, simplified
  until each has at most ``fence_max_vertices`` vertices and all together at
  most ``fence_total_vertices``.

Every polygon is checked against the route after simplification: the inclusion
polygon must contain every leg, and no exclusion polygon may touch one. A
polygon that cannot be made to fit is left out (and counted).
ArduPilot's own Dijkstra avoidance (OA_TYPE=2) can then re-route on board
around the same fences.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.geo import LocalFrame, metric_frame
from usvmission.grid.model import Model

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Fences:
    """Fence polygons as lon/lat rings (closing vertex omitted)."""

    inclusion: tuple[FloatArray, ...]
    exclusion: tuple[FloatArray, ...]
    dropped: int = 0


def _metric(model: Model, route_lonlat: FloatArray) -> LocalFrame:
    if model.frame.kind == "tmerc":
        return model.frame
    mid = route_lonlat.mean(axis=0)
    return metric_frame(float(mid[0]), float(mid[1]))


def _ring(poly: shapely.Polygon, frame: LocalFrame) -> FloatArray:
    coords = shapely.get_coordinates(shapely.get_exterior_ring(shapely.orient_polygons(poly)))[:-1]
    lon, lat = frame.to_lonlat(coords[:, 0], coords[:, 1])
    return np.column_stack([lon, lat])


def _fit(poly: shapely.Polygon, ok: Callable[[shapely.Polygon], bool], max_vertices: int,
         start_tol: float) -> shapely.Polygon | None:
    """Simplify until at most ``max_vertices`` and ``ok(p)``; None if impossible."""
    tol = start_tol
    candidate = shapely.Polygon(shapely.get_exterior_ring(poly))
    for _ in range(14):
        simple = shapely.simplify(candidate, tol, preserve_topology=True)
        if simple.geom_type == "Polygon" and not simple.is_empty:
            n = len(simple.exterior.coords) - 1
            if 3 <= n <= max_vertices and ok(simple):
                return simple
        tol *= 1.8
    return None


def build_fences(model: Model, route_lonlat: FloatArray, margin_m: float, max_vertices: int, total_vertices: int) -> Fences:
    """Inclusion and exclusion fences for a route (see module docstring)."""
    frame = _metric(model, route_lonlat)
    x, y = frame.to_xy(route_lonlat[:, 0], route_lonlat[:, 1])
    route = shapely.LineString(np.column_stack([x, y]))
    water = model.area.water
    if model.frame is not frame:
        water = frame.geometry_to_xy(model.frame.geometry_to_lonlat(water))
    area = shapely.buffer(route, margin_m, quad_segs=4)
    inc = _fit(area, lambda p: shapely.covers(shapely.buffer(p, 1e-6), route), max_vertices, margin_m / 20)
    if inc is None:
        inc = shapely.convex_hull(area)
    blocked = shapely.difference(inc, water)
    parts = [p for p in shapely.get_parts(shapely.make_valid(blocked)) if p.geom_type == "Polygon" and p.area > 1.0]
    parts.sort(key=lambda p: shapely.distance(p, route))
    clear = shapely.buffer(route, 0.5)
    exclusion = []
    budget = total_vertices - (len(inc.exterior.coords) - 1)
    dropped = 0
    for part in parts:
        fit = _fit(part, lambda p: not shapely.intersects(p, clear), min(max_vertices, budget), 5.0)
        if fit is None:
            dropped += 1
            continue
        exclusion.append(fit)
        budget -= len(fit.exterior.coords) - 1
        if budget < 3:
            dropped += len(parts) - len(exclusion) - dropped
            break
    return Fences((_ring(inc, frame),), tuple(_ring(p, frame) for p in exclusion), dropped)
