"""
Geofence and rally points from the chart around a route, within the vehicle's fence storage.

On Rover a fence works by stopping the boat at its edge, so a fence is worth exactly the unsafe water it keeps
out. The invariant built to (issue 30): the area the fence allows, its inclusion less its exclusions, holds **no
charted land** and as little other unsafe water (too shallow, dangers, structures, closed areas: everything
outside the chart's free water) as the storage allows, while it holds every leg with ``route_clear_m`` to spare.

* **The inclusion** is an *inner* simplification of the route's own free water within ``margin_m`` of it (the
  parts of the free water the route runs through, before the hazard clearance is taken): the outline is shrunk
  by the simplification's tolerance first, so the simplified polygon stays inside the water it outlines. So the
  inclusion itself lets in no unsafe water but what the outline encloses: the islands, shoals and dangers wholly
  inside it (its holes).
* **Exclusions** cover those enclosed parts: an *outer* simplification of each (grown by the tolerance first, so
  it covers the part), never within ``route_clear_m`` of a leg. Parts holding land come first, then the largest
  unsafe areas, while the storage lasts; what does not fit is reported (its area, distance and why).
* **The margin** is tried from ``margin_m`` down to the least that holds the route: the fence kept is the one that
  keeps all land out and then lets in the least unsafe water (a wide margin gives the boat room and ArduPilot's
  own avoidance space to work in; a narrow one encloses fewer islands). Where no margin keeps the land out
  within the storage, :class:`~usvmission.errors.FenceError` says so.

``fence_allowed_unsafe`` measures what a fence lets in from the chart's own features (LNDARE, DEPARE/DRGARE
shallower than the vessel needs, UWTROC/WRECKS/OBSTRN within the clearance), not from our navigable-water model.
ArduPilot's own Dijkstra avoidance (OA_TYPE=2) can then re-route on board around the same fences.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.errors import FenceError
from usvmission.geo import LocalFrame, metric_frame
from usvmission.mission.fencestore import FenceStorage

FloatArray = npt.NDArray[np.float64]
#: Unsafe parts smaller than this (m^2: slivers of the simplification) are not worth a polygon.
MIN_PART_M2 = 25.0


@dataclass(frozen=True)
class FenceOmission:
    """An unsafe part inside the inclusion that has no exclusion fence."""

    distance_m: float
    area_m2: float
    reason: str
    lat_deg: float = float("nan")
    lon_deg: float = float("nan")
    land_m2: float = 0.0


@dataclass(frozen=True)
class Fences:
    """Fence polygons as lon/lat rings (closing vertex omitted), the parts left out, and what the fence lets in."""

    inclusion: tuple[FloatArray, ...]
    exclusion: tuple[FloatArray, ...]
    left_out: tuple[FenceOmission, ...] = field(default=())
    storage_bytes: int = 0
    margin_m: float = 0.0
    allowed_unsafe_m2: float = 0.0  # by our model: the allowed area outside the free water
    allowed_land_m2: float = 0.0

    @property
    def dropped(self) -> int:
        """How many unsafe parts got no exclusion fence."""
        return len(self.left_out)


def fence_frame(model: Any, route_lonlat: FloatArray) -> LocalFrame:
    """The metric plane fences are built and measured in: the model's own, or one about the route."""
    if model.frame.kind == "tmerc":
        return model.frame  # type: ignore[no-any-return]
    mid = route_lonlat.mean(axis=0)
    return metric_frame(float(mid[0]), float(mid[1]))


def _ring(poly: shapely.Polygon, frame: LocalFrame) -> FloatArray:
    coords = shapely.get_coordinates(shapely.get_exterior_ring(shapely.orient_polygons(poly)))[:-1]
    lon, lat = frame.to_lonlat(coords[:, 0], coords[:, 1])
    return np.column_stack([lon, lat])


def _vertices(poly: shapely.Polygon) -> int:
    return len(poly.exterior.coords) - 1


def _polygon(geom: shapely.Geometry) -> shapely.Polygon | None:
    """The geometry as one polygon without holes (its largest part), or None."""
    if geom is None or shapely.is_empty(geom):
        return None
    parts = [p for p in shapely.get_parts(geom) if p.geom_type == "Polygon" and not p.is_empty]
    if not parts:
        return None
    big = max(parts, key=lambda p: p.area)
    return shapely.Polygon(shapely.get_exterior_ring(big))


def ladder(poly: shapely.Polygon, ok: Callable[[shapely.Polygon], bool], max_vertices: int, start_tol: float,
           grow: bool, steps: int = 14) -> list[shapely.Polygon]:
    """
    Simplifications of ``poly``'s outline that pass ``ok``, finest first, each with fewer vertices than the last.

    ``grow`` False: inner ones (the outline shrunk by the tolerance, then simplified by it: they lie inside
    ``poly``); True: outer ones (grown, then simplified: they cover ``poly``). Tolerances grow by 1.8 from
    ``start_tol``; shapes over ``max_vertices`` or not a single polygon are skipped.
    """
    outline = shapely.Polygon(shapely.get_exterior_ring(poly))
    out: list[shapely.Polygon] = []
    tol = start_tol
    for _ in range(steps):
        moved = shapely.buffer(outline, tol if grow else -tol, quad_segs=2, join_style="mitre", mitre_limit=2.0)
        simple = _polygon(shapely.simplify(moved, tol, preserve_topology=True))
        tol *= 1.8
        if simple is None:
            continue
        n = _vertices(simple)
        if not 3 <= n <= max_vertices or (out and n >= _vertices(out[-1])) or not ok(simple):
            continue
        out.append(simple)
    return out


@dataclass
class _Part:
    """An unsafe part inside an inclusion, with its outer simplifications (finest first)."""

    geom: shapely.Geometry
    land_m2: float
    distance_m: float
    options: list[shapely.Polygon]
    at: int = -1  # the option chosen (-1: none)


def _free_water(model: Any, frame: LocalFrame) -> tuple[shapely.Geometry, shapely.Geometry]:
    """The chart's free water (before the clearance) and its land, in ``frame``."""
    area = model.area
    free = getattr(area, "free", None)
    if free is None or shapely.is_empty(free):
        free = area.water
    land = getattr(area, "land", None)
    if land is None:
        land = shapely.Polygon()
    if model.frame is not frame:
        free = frame.geometry_to_xy(model.frame.geometry_to_lonlat(free))
        land = frame.geometry_to_xy(model.frame.geometry_to_lonlat(land))
    return free, land


def build_fences(model: Any, route_lonlat: FloatArray, margin_m: float, max_vertices: int, total_vertices: int,
                 storage: FenceStorage = FenceStorage(), route_clear_m: float = 5.0) -> Fences:
    """
    Inclusion and exclusion fences for a route that fit ``storage`` and ``total_vertices`` (module docstring).

    Parameters
    ----------
    route_lonlat
        The route the vehicle sails, home first, (lon, lat) rows.
    margin_m
        Widest operating area around the route (the inclusion is never farther from a leg).
    max_vertices, total_vertices
        Vertices per polygon and over all polygons.
    storage
        The vehicle's fence storage; the fence never exceeds ``storage.usable_bytes``.
    route_clear_m
        Least distance between a leg and any fence edge.

    Raises
    ------
    FenceError
        No fence within the storage keeps the charted land out of the area it allows.
    """
    frame = fence_frame(model, route_lonlat)
    x, y = frame.to_xy(route_lonlat[:, 0], route_lonlat[:, 1])
    route = shapely.LineString(np.column_stack([x, y]))
    free, land = _free_water(model, frame)
    shapely.prepare(free)
    held = shapely.buffer(route, route_clear_m, quad_segs=4)
    margins: list[float] = []
    m = margin_m
    while m >= 2 * route_clear_m and len(margins) < 6:
        margins.append(m)
        m /= 2.0
    margins = margins or [margin_m]
    best: tuple[tuple[float, float, float], Fences] | None = None
    reasons: list[str] = []
    for m in margins:
        got = _fence_for_margin(route, held, free, land, m, max_vertices, total_vertices, storage, route_clear_m, frame)
        if isinstance(got, str):
            reasons.append(f"{m:g} m: {got}")
            continue
        key = (got.allowed_land_m2, got.allowed_unsafe_m2, -m)
        if best is None or key < best[0]:
            best = (key, got)
    if best is None or best[1].allowed_land_m2 > 1.0:
        land_note = (f"{best[1].allowed_land_m2:.0f} m^2 of land would stay inside it" if best is not None
                     else "; ".join(reasons[:2]))
        raise FenceError(f"no fence within the vehicle's {storage.usable_bytes} usable bytes of fence storage keeps "
                         f"the charted land out of this route's operating area ({land_note}): plan it in parts "
                         "(several specs, or [mission] item_limit to split the mission), or export it without a "
                         "fence ([mission] fence = false)")
    return best[1]


def _fence_for_margin(route: shapely.LineString, held: shapely.Geometry, free: shapely.Geometry,
                      land: shapely.Geometry, margin_m: float, max_vertices: int, total_vertices: int,
                      storage: FenceStorage, route_clear_m: float, frame: LocalFrame) -> Fences | str:
    """The best fence with an inclusion at most ``margin_m`` from the route, or why there is none."""
    band = shapely.buffer(route, margin_m, quad_segs=4)
    near = shapely.intersection(band, free)
    own = [p for p in shapely.get_parts(near) if shapely.intersects(p, held)]
    water = shapely.union_all([*own, held])  # the route's own water (and the legs themselves, always)
    outline = _polygon(water)
    if outline is None:
        return "no water round the route"
    tol0 = max(0.5, min(margin_m, 50.0) / 40.0)
    inc_options = ladder(outline, lambda p: bool(shapely.covers(p, held)), min(max_vertices, total_vertices), tol0,
                         grow=False)
    if not inc_options:
        return f"no inclusion of at most {min(max_vertices, total_vertices)} vertices holds the route"
    inc_at = len(inc_options) - 1
    inc = inc_options[inc_at]
    spent = storage.polygons_bytes([_vertices(inc)])
    if spent > storage.usable_bytes:
        return "the inclusion alone does not fit the storage"
    verts = _vertices(inc)
    shapely.prepare(held)
    parts: list[_Part] = []
    for p in shapely.get_parts(shapely.make_valid(shapely.difference(inc_options[0], free))):
        if p.geom_type != "Polygon" or p.area < MIN_PART_M2:
            continue
        land_m2 = float(shapely.area(shapely.intersection(p, land))) if not shapely.is_empty(land) else 0.0
        dist = float(shapely.distance(p, route))
        gap = max(0.5, (dist - route_clear_m) / 2.0)
        options = ladder(p, lambda q: not shapely.intersects(q, held), max_vertices, min(gap, 5.0), grow=True)
        parts.append(_Part(p, land_m2, dist, options))
    parts.sort(key=lambda q: (-(q.land_m2 > 1.0), -q.geom.area, q.distance_m))  # land first, then the largest
    for q in parts:
        if not q.options:
            continue
        cost = storage.polygon_cost(_vertices(q.options[-1]))
        if spent + cost <= storage.usable_bytes and verts + _vertices(q.options[-1]) <= total_vertices:
            q.at = len(q.options) - 1
            spent += cost
            verts += _vertices(q.options[-1])
    changed = True
    while changed:  # refine one step at a time: the inclusion first (it lets in most), then the exclusions in order
        changed = False
        steps: list[tuple[str, int]] = [("inc", 0)] + [("exc", k) for k, q in enumerate(parts) if q.at > 0]
        for kind, k in steps:
            if kind == "inc":
                if inc_at == 0:
                    continue
                extra = _vertices(inc_options[inc_at - 1]) - _vertices(inc_options[inc_at])
            else:
                q = parts[k]
                extra = _vertices(q.options[q.at - 1]) - _vertices(q.options[q.at])
            if spent + storage.vertex_bytes * extra <= storage.usable_bytes and verts + extra <= total_vertices:
                if kind == "inc":
                    inc_at -= 1
                else:
                    parts[k].at -= 1
                spent += storage.vertex_bytes * extra
                verts += extra
                changed = True
    inc = inc_options[inc_at]
    exclusion = [q.options[q.at] for q in parts if q.at >= 0]
    allowed = shapely.difference(inc, shapely.union_all(exclusion)) if exclusion else inc
    unsafe = shapely.difference(allowed, free)
    land_in = float(shapely.area(shapely.intersection(allowed, land))) if not shapely.is_empty(land) else 0.0
    left_out: list[FenceOmission] = []
    for q in parts:
        if q.at >= 0 or not shapely.intersects(q.geom, inc):
            continue
        c = shapely.centroid(q.geom)
        lon, lat = frame.to_lonlat(float(c.x), float(c.y))
        why = (f"no outline of at most {max_vertices} vertices stays {route_clear_m:g} m from the route"
               if not q.options else f"no room left in the vehicle's fence storage ({storage.usable_bytes} usable "
                                     "bytes, land and the largest parts first)")
        left_out.append(FenceOmission(q.distance_m, float(q.geom.area), why, float(lat), float(lon), q.land_m2))
    return Fences((_ring(inc, frame),), tuple(_ring(p, frame) for p in exclusion), tuple(left_out), spent, margin_m,
                  float(shapely.area(unsafe)), land_in)


def allowed_area(fences: Fences, frame: LocalFrame) -> shapely.Geometry:
    """The area a fence allows (inclusion less exclusions), in ``frame``."""
    def poly(ring: FloatArray) -> shapely.Polygon:
        x, y = frame.to_xy(ring[:, 0], ring[:, 1])
        return shapely.Polygon(np.column_stack([x, y]))

    inc = shapely.intersection_all([poly(r) for r in fences.inclusion])
    exc = [poly(r) for r in fences.exclusion]
    return shapely.difference(inc, shapely.union_all(exc)) if exc else inc


@dataclass(frozen=True)
class UnsafeInside:
    """One charted feature a fence lets the boat reach: its class, name, where, how much and how far."""

    object_class: str
    name: str
    lat_deg: float
    lon_deg: float
    area_m2: float
    distance_m: float


def fence_allowed_unsafe(chart: Any, fences: Fences, frame: LocalFrame, route_lonlat: FloatArray,
                         required_depth_m: float, clearance_m: float) -> tuple[dict[str, float], list[UnsafeInside]]:
    """
    What the fence lets in, measured from the chart's own features: per S-57 class the m^2 of the allowed area
    over LNDARE, over DEPARE/DRGARE shallower than ``required_depth_m`` (or with no depth), and within
    ``clearance_m`` of UWTROC/WRECKS/OBSTRN with no sounding or one shallower than that; and each such feature.
    """
    allowed = allowed_area(fences, frame)
    shapely.prepare(allowed)
    x, y = frame.to_xy(route_lonlat[:, 0], route_lonlat[:, 1])
    route = shapely.LineString(np.column_stack([x, y]))
    by_class: dict[str, float] = {}
    found: list[UnsafeInside] = []

    def add(cls: str, geoms: Sequence[shapely.Geometry], names: Sequence[str]) -> None:
        total = 0.0
        for g, name in zip(geoms, names):
            if not shapely.intersects(allowed, g):
                continue
            inside = shapely.intersection(allowed, g)
            a = float(shapely.area(inside))
            if a < 1.0:
                continue
            total += a
            c = shapely.point_on_surface(inside)
            lon, lat = frame.to_lonlat(float(c.x), float(c.y))
            found.append(UnsafeInside(cls, name, float(lat), float(lon), a, float(shapely.distance(g, route))))
        if total > 0:
            by_class[cls] = by_class.get(cls, 0.0) + total

    def layer(name: str, dims: int | None = 2) -> tuple[Any, list[shapely.Geometry], list[str]]:
        lay = chart.layer(name)
        if dims is not None:
            lay = lay.of_dimension(dims)
        geoms = [frame.geometry_to_xy(g) for g in lay.geometries]
        names = [str(n) if n else "" for n in lay.text_attribute("OBJNAM")] if len(lay) else []
        return lay, geoms, names

    _, land, names = layer("LNDARE")
    add("LNDARE", land, names)
    for cls in ("DEPARE", "DRGARE"):
        lay, geoms, names = layer(cls)
        if not geoms:
            continue
        depth = lay.attribute("DRVAL1")
        shallow = ~(depth >= required_depth_m)  # NaN (no depth charted) counts as shallow
        add(cls, [g for g, s in zip(geoms, shallow) if s], [n for n, s in zip(names, shallow) if s])
    for cls in ("UWTROC", "WRECKS", "OBSTRN"):
        lay, geoms, names = layer(cls, None)
        if not geoms:
            continue
        sounding = lay.attribute("VALSOU")
        danger = ~(sounding >= required_depth_m)
        add(cls, [shapely.buffer(g, clearance_m) for g, d in zip(geoms, danger) if d],
            [n for n, d in zip(names, danger) if d])
    return by_class, found


def land_inside(chart: Any, fence: Sequence[Any]) -> float:
    """m^2 of the chart's LNDARE inside the area a fence (its mission items) allows; 0 without a polygon."""
    from usvmission.mission.fence_area import fence_rings

    rings = [(inc, np.array(r, dtype=float)) for inc, r in fence_rings(fence) if len(r) >= 3]
    inclusion = tuple(r for inc, r in rings if inc)
    if not inclusion:
        return 0.0
    frame = metric_frame(float(inclusion[0][0, 0]), float(inclusion[0][0, 1]))
    allowed = allowed_area(Fences(inclusion, tuple(r for inc, r in rings if not inc)), frame)
    land = [frame.geometry_to_xy(g) for g in chart.layer("LNDARE").of_dimension(2).geometries]
    return float(shapely.area(shapely.intersection(allowed, shapely.union_all(land)))) if land else 0.0
