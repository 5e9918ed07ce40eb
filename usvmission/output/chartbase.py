"""
An ENC-like base for route, check and survey pictures: what a navigator reads on a chart plotter.

Depth areas (DEPARE, DRGARE) shaded by their least depth against the vessel's safety depth, land, the
obstacles, the soundings near the route (the shallower than the safety depth in bold), where no chart covers
the view, and the limit of the water the vessel may use: every danger the hazard clearance away, the line the
route check judges by. Areas with special conditions and traffic lanes are drawn where they are in view, and the
legend lists only what was drawn. Hex cells belong to the grid picture (:func:`usvmission.output.plot.grid_picture`).

Pure values: this module says what to draw (:class:`Drawing`, in the picture's plane) and
:mod:`usvmission.output.plot`, the one module that imports matplotlib, draws it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.output import palette
from usvmission.output.palette import RGBA

if TYPE_CHECKING:
    from usvmission.charts.chart import Chart
    from usvmission.charts.navigable import NavigableArea
    from usvmission.geo import LocalFrame

#: Soundings labelled near the route: within this many metres of it, at most this many (the shallowest kept).
SOUNDINGS_WITHIN_M = 250.0
MAX_SOUNDINGS = 150
#: A part of the view smaller than this share of it is not worth a legend entry ("no chart", "no depth").
VISIBLE_SHARE = 2e-3


@dataclass(frozen=True)
class Fill:
    """Polygons filled (holes kept), with an outline."""

    geometry: shapely.Geometry
    face: RGBA
    edge: RGBA | None = None
    width: float = 0.0
    zorder: float = 1.0
    hatch: str | None = None
    style: str = "-"


@dataclass(frozen=True)
class Lines:
    """Polylines, each an ``(n, 2)`` array."""

    coords: tuple[npt.NDArray[np.float64], ...]
    colour: RGBA
    width: float = 0.6
    zorder: float = 1.5
    style: str = "-"


@dataclass(frozen=True)
class Label:
    """A small text on the map (a sounding's depth)."""

    x: float
    y: float
    text: str
    colour: RGBA
    bold: bool = False
    zorder: float = 1.6
    tag: str = ""


@dataclass(frozen=True)
class Arrow:
    """An arrow from ``start`` to ``end`` (a traffic lane's direction)."""

    start: tuple[float, float]
    end: tuple[float, float]
    colour: RGBA
    zorder: float = 1.4


@dataclass(frozen=True)
class Key:
    """A legend entry: a filled patch, or a line (with an optional marker)."""

    label: str
    kind: str = "patch"
    face: RGBA | str = "none"
    edge: RGBA | str = "none"
    hatch: str | None = None
    style: str = "-"
    marker: str = ""
    width: float = 1.5


@dataclass
class Drawing:
    """What to draw, in order, and the legend entries of what was drawn."""

    items: list[Fill | Lines | Label | Arrow] = field(default_factory=list)
    keys: list[Key] = field(default_factory=list)

    def fill(self, geometry: shapely.Geometry, face: RGBA, key: Key | None = None, **style: object) -> bool:
        """Add a fill of ``geometry`` where it has any polygon (with its legend entry); whether it had."""
        if not polygons(geometry).size:
            return False
        self.items.append(Fill(geometry, face, **style))  # type: ignore[arg-type]
        if key is not None:
            self.keys.append(key)
        return True

    def extend(self, other: Drawing) -> None:
        self.items += other.items
        self.keys += other.keys


def polygons(geom: shapely.Geometry) -> npt.NDArray[np.object_]:
    """Every polygon inside a geometry (or an array of them), however deeply nested in collections."""
    parts = np.atleast_1d(np.asarray(geom, dtype=object))
    while True:
        multi = shapely.get_type_id(parts) >= 4
        if not multi.any():
            break
        parts = np.concatenate([parts[~multi], shapely.get_parts(parts[multi])])
    out: npt.NDArray[np.object_] = parts[shapely.get_type_id(parts) == 3]
    return out


def _in_view(chart: Chart, name: str, frame: LocalFrame, view: shapely.Geometry, view_ll: shapely.Geometry,
             dim: int) -> tuple[npt.NDArray[np.object_], npt.NDArray[np.bool_]]:
    """The features of class ``name`` of dimension ``dim`` that meet the view, in the plane and clipped to it."""
    layer = chart.layer(name)
    if not len(layer):
        return np.empty(0, dtype=object), np.zeros(0, dtype=bool)
    geoms = layer.geometries
    keep = (shapely.get_dimensions(geoms) == dim) & shapely.intersects(geoms, view_ll)
    if not keep.any():
        return np.empty(0, dtype=object), keep
    plane = shapely.intersection(frame.geometry_to_xy(geoms[keep]), view)
    return plane, keep


def depth_shades(safety_m: float) -> tuple[float, float]:
    """The shallow and deep contours of the four shades: the safety depth, and twice it (at least 10 m)."""
    return safety_m, max(2.0 * safety_m, 10.0)


def chart_base(chart: Chart, frame: LocalFrame, view_xy: tuple[float, float, float, float], safety_m: float,
               area: NavigableArea | None = None, near_xy: Sequence[npt.NDArray[np.float64]] = (),
               clearance_m: float | None = None, unit_m: float = 1.0) -> Drawing:
    """
    The chart under a picture's view (``view_xy``: x0, y0, x1, y1 in ``frame``).

    Parameters
    ----------
    safety_m
        The vessel's safety depth (draft + under-keel clearance): water shallower than it is shaded dark.
    area
        The navigable area the route is judged by: its obstacles and the limit of its water are drawn.
    near_xy
        The route's polylines: the soundings within :data:`SOUNDINGS_WITHIN_M` of them are labelled.
    clearance_m
        The hazard clearance, for the legend's text.
    unit_m
        Metres a unit of the plane (111 320 for a lon/lat plane, near enough for choosing soundings).
    """
    view = shapely.box(*view_xy)
    span = max(view_xy[2] - view_xy[0], view_xy[3] - view_xy[1])
    view_ll = shapely.envelope(frame.geometry_to_lonlat(shapely.segmentize(view, span / 16)))
    shallow_m, deep_m = depth_shades(safety_m)
    words = palette.depth_legend(shallow_m, deep_m)
    out = Drawing()
    covered = shapely.intersection(frame.geometry_to_xy(chart.coverage()), view)
    uncharted = shapely.difference(view, covered)
    if shapely.area(uncharted) > VISIBLE_SHARE * shapely.area(view):
        out.fill(uncharted, palette.NO_CHART, Key("no chart covers this", face=palette.NO_CHART, hatch="//"),
                 zorder=0.5, hatch="//")
    bands: dict[str, list[shapely.Geometry]] = {"deep": [], "medium": [], "shallow": [], "drying": []}
    for name in ("DEPARE", "DRGARE"):
        plane, keep = _in_view(chart, name, frame, view, view_ll, 2)
        if not plane.size:
            continue
        for g, d in zip(plane, chart.layer(name).attribute("DRVAL1")[keep]):
            band = ("drying" if d < 0 else "shallow" if d < shallow_m else "medium" if d < deep_m else "deep") \
                if np.isfinite(d) else "shallow"
            bands[band].append(g)
    colours = {"deep": palette.DEEP, "medium": palette.MEDIUM, "shallow": palette.SHALLOW, "drying": palette.DRYING}
    rim = (0.55, 0.65, 0.8, 1.0)
    for band in ("deep", "medium", "shallow", "drying"):
        if bands[band]:
            out.fill(np.asarray(bands[band], dtype=object), colours[band],
                     Key(words[band], face=colours[band], edge=rim), edge=rim, width=0.2, zorder=0.7)
    land, _ = _in_view(chart, "LNDARE", frame, view, view_ll, 2)
    if land.size:
        out.fill(land, palette.LAND, Key("land", face=palette.LAND, edge=palette.LAND_EDGE), edge=palette.LAND_EDGE,
                 width=0.5, zorder=1.0)
    known = shapely.union_all(np.concatenate([*map(np.asarray, bands.values()), land]).astype(object))
    unknown = shapely.difference(covered, known)
    if shapely.area(unknown) > VISIBLE_SHARE * shapely.area(view):  # charted, but no depth area says how deep
        out.fill(unknown, palette.NO_DEPTH, Key("charted, but no depth given (no DEPARE)", face=palette.NO_DEPTH),
                 zorder=0.6)
    if area is not None:
        out.extend(area_drawing(area, view, clearance_m))
    out.extend(soundings(chart, frame, view, view_ll, near_xy, safety_m, SOUNDINGS_WITHIN_M / unit_m))
    return out


#: Areas with special conditions by action: fill, edge, edge style, hatch.
AREA_STYLE: dict[str, tuple[RGBA, RGBA, str, str | None]] = {
    "closed": ((0.8, 0.1, 0.1, 0.12), (0.75, 0.05, 0.05, 1.0), "-", "xx"),
    "avoid": ((1.0, 1.0, 1.0, 0.0), (0.95, 0.5, 0.0, 1.0), "--", None),
    "caution": ((1.0, 0.85, 0.0, 0.18), (0.8, 0.62, 0.0, 1.0), ":", None),
}


def area_drawing(area: NavigableArea, view: shapely.Geometry, clearance_m: float | None,
                 limit: bool = True) -> Drawing:
    """Obstacles, areas with special conditions, traffic lanes and (``limit``) the limit of the usable water,
    where in view."""
    out = Drawing()
    out.fill(shapely.intersection(area.hazards, view), palette.OBSTACLE,
             Key("obstacle", face=palette.OBSTACLE, edge=palette.OBSTACLE_EDGE), edge=palette.OBSTACLE_EDGE,
             width=0.6, zorder=1.2)
    for action, (face, edge, style, hatch) in AREA_STYLE.items():
        found = [a.geometry for a in area.areas if a.action == action and shapely.intersects(a.geometry, view)]
        if found:
            what = "not navigable" if action == "closed" else "weights raised"
            out.fill(shapely.intersection(shapely.union_all(found), view), face,
                     Key(f"{action} area ({what})", face=face, edge=edge, hatch=hatch), edge=edge, width=1.0,
                     zorder=1.3, hatch=hatch, style=style)
    lanes = [lane for lane in area.lanes if shapely.intersects(lane.geometry, view)]
    for lane in lanes:
        out.fill(lane.geometry, (1.0, 1.0, 1.0, 0.0), edge=palette.LANE, width=0.9, zorder=1.3)
        cx, cy = shapely.get_coordinates(shapely.point_on_surface(shapely.intersection(lane.geometry, view)))[0]
        b = shapely.bounds(lane.geometry)
        length = 0.15 * max(b[2] - b[0], b[3] - b[1])
        dx, dy = np.sin(np.radians(lane.orient_deg)) * length, np.cos(np.radians(lane.orient_deg)) * length
        out.items.append(Arrow((float(cx), float(cy)), (float(cx + dx), float(cy + dy)), palette.LANE))
    if lanes:
        out.keys.append(Key("traffic lane (arrow: direction of traffic)", kind="line", edge=palette.LANE, marker=">"))
    if limit:  # the water's boundary where a danger makes it, not along the edge of the area charted
        keep_off = 1.05 * (clearance_m or 0.0) + 1e-6 * _span(view)  # the water keeps the clearance from it too
        box_edge = shapely.buffer(shapely.boundary(area.coverage), keep_off)
        edge_lines = shapely.difference(shapely.intersection(shapely.boundary(area.water), view), box_edge)
        if not shapely.is_empty(edge_lines):
            merged = shapely.line_merge(edge_lines) if shapely.get_type_id(edge_lines) == 5 else edge_lines
            coords = tuple(c for c in (shapely.get_coordinates(g) for g in shapely.get_parts(merged)) if len(c) >= 2)
            if coords:
                out.items.append(Lines(coords, palette.CLEARANCE_LIMIT))
                kept = f" ({clearance_m:g} m)" if clearance_m is not None else ""
                out.keys.append(Key(f"limit of the water the vessel may use: the hazard clearance{kept} kept "
                                    "(routes are checked against it)", kind="line", edge=palette.CLEARANCE_LIMIT,
                                    width=0.8))
    return out


def _span(view: shapely.Geometry) -> float:
    x0, y0, x1, y1 = shapely.bounds(view)
    return float(max(x1 - x0, y1 - y0))


def soundings(chart: Chart, frame: LocalFrame, view: shapely.Geometry, view_ll: shapely.Geometry,
              near_xy: Sequence[npt.NDArray[np.float64]], safety_m: float, within: float) -> Drawing:
    """The soundings within ``within`` of the route as depth figures: the shallowest in each patch of the view,
    at most :data:`MAX_SOUNDINGS`; bold where shallower than the safety depth."""
    out = Drawing()
    lines = [shapely.linestrings(p) for p in near_xy if len(p) >= 2]
    layer = chart.layer("SOUNDG")
    if not lines or not len(layer):
        return out
    keep = shapely.intersects(layer.geometries, view_ll)
    if not keep.any():
        return out
    ll = shapely.get_coordinates(layer.geometries[keep])
    depth = layer.attribute("DEPTH")[keep]
    if len(ll) != len(depth):  # a multipoint sounding layer: no depth per point to show
        return out
    x, y = frame.to_xy(ll[:, 0], ll[:, 1])
    near = shapely.dwithin(shapely.union_all(lines), shapely.points(x, y), within) & np.isfinite(depth)
    if not near.any():
        return out
    x, y, depth = x[near], y[near], depth[near]
    patch = _span(view) / 45.0  # one figure a patch, the shallowest: the figures never pile up
    key = np.floor(x / patch).astype(np.int64) * 1_000_003 + np.floor(y / patch).astype(np.int64)
    order = np.lexsort((depth, key))
    first = np.r_[True, key[order][1:] != key[order][:-1]]
    pick = order[first]
    for k in pick[np.argsort(depth[pick])][:MAX_SOUNDINGS]:
        shoal = bool(depth[k] < safety_m)
        out.items.append(Label(float(x[k]), float(y[k]), f"{depth[k]:.1f}" if depth[k] < 10 else f"{depth[k]:.0f}",
                               (0.0, 0.0, 0.0, 1.0) if shoal else palette.SOUNDING, shoal, tag="sounding"))
    out.keys.append(Key(f"soundings near the route, m (bold: under {safety_m:g} m)", kind="line",
                        edge=palette.SOUNDING, marker="$7.5$", style=""))
    return out
