"""
Geofence and rally points from the chart around a route, within the vehicle's fence storage.

* one inclusion polygon: the operating area, the route buffered by ``fence_margin_m`` and simplified;
* exclusion polygons: the unnavigable parts (land, shallows, hazard clearances) within the operating area.

ArduPilot keeps a fence in a few hundred bytes (:mod:`usvmission.mission.fencestore`), so the vertices are spent
where they protect the route. Every polygon has a ladder of simplifications, each checked against the route (the
inclusion must hold every leg with ``route_clear_m`` to spare, no exclusion may come within ``route_clear_m`` of
one). Each polygon first takes its coarsest safe shape, exclusions nearest the route first, while the storage
lasts; what is left is then spent refining them one step at a time, nearest first, the inclusion last. A polygon
left out is reported with why (no safe shape, or no room) and how far it is from the route.
ArduPilot's own Dijkstra avoidance (OA_TYPE=2) can then re-route on board around the same fences.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.geo import LocalFrame, metric_frame
from usvmission.grid.model import Model
from usvmission.mission.fencestore import FenceStorage

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class FenceOmission:
    """An unnavigable part inside the operating area that has no exclusion fence."""

    distance_m: float
    area_m2: float
    reason: str


@dataclass(frozen=True)
class Fences:
    """Fence polygons as lon/lat rings (closing vertex omitted), and the parts left out."""

    inclusion: tuple[FloatArray, ...]
    exclusion: tuple[FloatArray, ...]
    left_out: tuple[FenceOmission, ...] = field(default=())
    storage_bytes: int = 0

    @property
    def dropped(self) -> int:
        """How many unnavigable parts got no exclusion fence."""
        return len(self.left_out)


def _metric(model: Model, route_lonlat: FloatArray) -> LocalFrame:
    if model.frame.kind == "tmerc":
        return model.frame
    mid = route_lonlat.mean(axis=0)
    return metric_frame(float(mid[0]), float(mid[1]))


def _ring(poly: shapely.Polygon, frame: LocalFrame) -> FloatArray:
    coords = shapely.get_coordinates(shapely.get_exterior_ring(shapely.orient_polygons(poly)))[:-1]
    lon, lat = frame.to_lonlat(coords[:, 0], coords[:, 1])
    return np.column_stack([lon, lat])


def _vertices(poly: shapely.Polygon) -> int:
    return len(poly.exterior.coords) - 1


def ladder(poly: shapely.Polygon, ok: Callable[[shapely.Polygon], bool], max_vertices: int,
           start_tol: float, steps: int = 16) -> list[shapely.Polygon]:
    """
    Simplifications of ``poly``'s outline that pass ``ok``, finest first, each with fewer vertices than the last.

    Tolerances grow by 1.8 from ``start_tol``; shapes over ``max_vertices`` or not a single polygon are skipped.
    """
    outline = shapely.Polygon(shapely.get_exterior_ring(poly))
    out: list[shapely.Polygon] = []
    tol = start_tol
    for _ in range(steps):
        simple = shapely.simplify(outline, tol, preserve_topology=True)
        tol *= 1.8
        if simple.geom_type != "Polygon" or simple.is_empty:
            continue
        n = _vertices(simple)
        if not 3 <= n <= max_vertices or (out and n >= _vertices(out[-1])) or not ok(simple):
            continue
        out.append(simple)
    return out


def build_fences(model: Model, route_lonlat: FloatArray, margin_m: float, max_vertices: int, total_vertices: int,
                 storage: FenceStorage = FenceStorage(), route_clear_m: float = 5.0) -> Fences:
    """
    Inclusion and exclusion fences for a route that fit ``storage`` and ``total_vertices`` (module docstring).

    Parameters
    ----------
    route_lonlat
        The route the vehicle sails, home first, (lon, lat) rows.
    margin_m
        Width of the operating area around the route.
    max_vertices, total_vertices
        Vertices per polygon and over all polygons.
    storage
        The vehicle's fence storage; the fence never exceeds ``storage.usable_bytes``.
    route_clear_m
        Least distance between a leg and any fence edge.
    """
    frame = _metric(model, route_lonlat)
    x, y = frame.to_xy(route_lonlat[:, 0], route_lonlat[:, 1])
    route = shapely.LineString(np.column_stack([x, y]))
    water = model.area.water
    if model.frame is not frame:
        water = frame.geometry_to_xy(model.frame.geometry_to_lonlat(water))
    area = shapely.buffer(route, margin_m, quad_segs=4)
    held = shapely.buffer(route, route_clear_m, quad_segs=4)
    inc_options = ladder(area, lambda p: bool(shapely.covers(p, held)), max_vertices, margin_m / 20)
    if not inc_options:
        inc_options = ladder(shapely.convex_hull(area), lambda p: bool(shapely.covers(p, held)), max_vertices, 1.0)
    blocked = shapely.difference(area, water)
    parts = [p for p in shapely.get_parts(shapely.make_valid(blocked)) if p.geom_type == "Polygon" and p.area > 1.0]
    parts.sort(key=lambda p: float(shapely.distance(p, route)))
    inc = inc_options[-1] if inc_options else shapely.convex_hull(area)
    spent = storage.polygons_bytes([_vertices(inc)])
    verts = _vertices(inc)
    chosen: list[tuple[list[shapely.Polygon], int]] = []  # (options, index of the chosen one)
    left_out: list[FenceOmission] = []
    for part in parts:
        dist = float(shapely.distance(part, route))
        options = ladder(part, lambda p: not shapely.intersects(p, held), max_vertices, 5.0)
        if not options:
            left_out.append(FenceOmission(dist, float(part.area), f"no outline of at most {max_vertices} vertices "
                                          f"stays {route_clear_m:g} m from the route"))
            continue
        coarse = options[-1]
        cost = storage.polygon_cost(_vertices(coarse))
        if spent + cost > storage.usable_bytes or verts + _vertices(coarse) > total_vertices:
            left_out.append(FenceOmission(dist, float(part.area), f"no room left in the vehicle's fence storage "
                                          f"({storage.usable_bytes} usable bytes, nearer parts first)"))
            continue
        chosen.append((options, len(options) - 1))
        spent += cost
        verts += _vertices(coarse)
    inc_at = len(inc_options) - 1
    changed = True
    while changed:  # refine one step at a time: exclusions nearest first, then the inclusion
        changed = False
        for k, (options, at) in enumerate(chosen):
            if at == 0:
                continue
            extra = _vertices(options[at - 1]) - _vertices(options[at])
            if spent + storage.vertex_bytes * extra <= storage.usable_bytes and verts + extra <= total_vertices:
                chosen[k] = (options, at - 1)
                spent += storage.vertex_bytes * extra
                verts += extra
                changed = True
        if inc_at > 0:
            extra = _vertices(inc_options[inc_at - 1]) - _vertices(inc_options[inc_at])
            if spent + storage.vertex_bytes * extra <= storage.usable_bytes and verts + extra <= total_vertices:
                inc_at -= 1
                spent += storage.vertex_bytes * extra
                verts += extra
                changed = True
    if inc_options:
        inc = inc_options[inc_at]
    exclusion = [options[at] for options, at in chosen]
    return Fences((_ring(inc, frame),), tuple(_ring(p, frame) for p in exclusion), tuple(left_out), spent)
