"""
An ENC-like base for route, check and survey pictures: what a navigator reads on a chart plotter.

Depth areas (DEPARE, DRGARE) shaded by their charted depth against the vessel's safety depth, land, the
obstacles, the soundings near the route (the shallower than the safety depth in bold), where no chart covers
the view, and the limit of the water the vessel may use: every danger the hazard clearance away, the line the
route check judges by. Areas with special conditions and traffic lanes are drawn where they are in view, and the
legend lists only what was drawn. Hex cells belong to the grid picture (:func:`usvmission.output.plot.grid_picture`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.output import palette

if TYPE_CHECKING:
    from usvmission.charts.chart import Chart
    from usvmission.charts.navigable import NavigableArea
    from usvmission.geo import LocalFrame

#: Soundings labelled near the route: within this many metres of it, at most this many (the shallowest kept).
SOUNDINGS_WITHIN_M = 250.0
MAX_SOUNDINGS = 150


def polygon_paths(geom: shapely.Geometry) -> list[Any]:
    """A matplotlib Path per polygon of ``geom`` (any collection), its holes kept as holes."""
    from matplotlib.path import Path

    paths = []
    for poly in shapely.orient_polygons(polygons(geom)):  # holes wound against the shell: the fill leaves them out
        verts, codes = [], []
        for ring in (shapely.get_exterior_ring(poly), *shapely.get_interior_ring(poly, range(shapely.get_num_interior_rings(poly)))):
            c = shapely.get_coordinates(ring)
            if len(c) < 3:
                continue
            verts.append(c)
            codes.append(np.r_[Path.MOVETO, np.full(len(c) - 2, Path.LINETO), Path.CLOSEPOLY])
        if verts:
            paths.append(Path(np.concatenate(verts), np.concatenate(codes).astype(np.uint8)))
    return paths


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


def fill(ax: Any, geom: shapely.Geometry, zorder: float = 1.0, **style: Any) -> bool:
    """Fill the polygons of ``geom`` (holes kept); whether anything was drawn."""
    from matplotlib.collections import PathCollection

    paths = polygon_paths(geom)
    if paths:
        ax.add_collection(PathCollection(paths, zorder=zorder, **style))
    return bool(paths)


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


def draw_chart_base(ax: Any, chart: Chart, frame: LocalFrame, view_xy: tuple[float, float, float, float],
                    safety_m: float, area: NavigableArea | None = None,
                    near_xy: Sequence[npt.NDArray[np.float64]] = (), clearance_m: float | None = None,
                    unit_m: float = 1.0) -> list[Any]:
    """
    Draw the chart under a picture's view (``view_xy``: x0, y0, x1, y1 in ``frame``); the legend entries of
    what was drawn.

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
    from matplotlib.patches import Patch

    view = shapely.box(*view_xy)
    view_ll = shapely.envelope(frame.geometry_to_lonlat(shapely.segmentize(view, max(view_xy[2] - view_xy[0],
                                                                                       view_xy[3] - view_xy[1]) / 16)))
    shallow_m, deep_m = depth_shades(safety_m)
    words = palette.depth_legend(shallow_m, deep_m)
    handles: list[Any] = []
    covered = shapely.intersection(frame.geometry_to_xy(chart.coverage()), view)
    if shapely.area(shapely.difference(view, covered)) > 2e-3 * shapely.area(view):  # a visible part of it
        fill(ax, shapely.difference(view, covered), 0.5, facecolors=[palette.NO_CHART], edgecolors="none",
             hatch="//")
        handles.append(Patch(facecolor=palette.NO_CHART, hatch="//", label="no chart covers this"))
    bands: dict[str, list[Any]] = {"deep": [], "medium": [], "shallow": [], "drying": []}
    for name in ("DEPARE", "DRGARE"):
        plane, keep = _in_view(chart, name, frame, view, view_ll, 2)
        if not plane.size:
            continue
        drval1 = chart.layer(name).attribute("DRVAL1")[keep]
        for g, d in zip(plane, drval1):
            band = ("drying" if d < 0 else "shallow" if d < shallow_m else "medium" if d < deep_m else "deep") \
                if np.isfinite(d) else "shallow"
            bands[band].append(g)
    colours = {"deep": palette.DEEP, "medium": palette.MEDIUM, "shallow": palette.SHALLOW, "drying": palette.DRYING}
    for band in ("deep", "medium", "shallow", "drying"):
        if bands[band] and fill(ax, np.asarray(bands[band], dtype=object), 0.7, facecolors=[colours[band]],
                                edgecolors=[(0.55, 0.65, 0.8, 1.0)], linewidths=0.2):
            handles.append(Patch(facecolor=colours[band], edgecolor=(0.55, 0.65, 0.8), label=words[band]))
    land, _ = _in_view(chart, "LNDARE", frame, view, view_ll, 2)
    if land.size and fill(ax, land, 1.0, facecolors=[palette.LAND], edgecolors=[palette.LAND_EDGE], linewidths=0.5):
        handles.append(Patch(facecolor=palette.LAND, edgecolor=palette.LAND_EDGE, label="land"))
    known = shapely.union_all(np.concatenate([*map(np.asarray, bands.values()), land]).astype(object))
    unknown = shapely.difference(covered, known)
    if shapely.area(unknown) > 2e-3 * shapely.area(view):  # charted, but no depth area says how deep
        fill(ax, unknown, 0.6, facecolors=[palette.NO_DEPTH], edgecolors="none")
        handles.append(Patch(facecolor=palette.NO_DEPTH, label="charted, but no depth given (no DEPARE)"))
    if area is not None:
        handles += area_layers(ax, area, view, clearance_m)
    handles += _soundings(ax, chart, frame, view, view_ll, near_xy, safety_m, SOUNDINGS_WITHIN_M / unit_m)
    return handles


def area_layers(ax: Any, area: NavigableArea, view: shapely.Geometry, clearance_m: float | None,
                limit: bool = True) -> list[Any]:
    """Obstacles, areas with special conditions, traffic lanes and (``limit``) the limit of the usable water,
    where in view."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles: list[Any] = []
    hazards = shapely.intersection(area.hazards, view)
    if not shapely.is_empty(hazards) and fill(ax, hazards, 1.2, facecolors=[palette.OBSTACLE],
                                              edgecolors=[palette.OBSTACLE_EDGE], linewidths=0.6):
        handles.append(Patch(facecolor=palette.OBSTACLE, edgecolor=palette.OBSTACLE_EDGE, label="obstacle"))
    for action, style in AREA_STYLE.items():
        found = [a.geometry for a in area.areas if a.action == action and shapely.intersects(a.geometry, view)]
        if found and fill(ax, shapely.intersection(shapely.union_all(found), view), 1.3, **style):
            handles.append(Patch(facecolor=style["facecolors"][0], edgecolor=style["edgecolors"][0],
                                 hatch=style.get("hatch"),
                                 label=f"{action} area ({'not navigable' if action == 'closed' else 'weights raised'})"))
    lanes = [lane for lane in area.lanes if shapely.intersects(lane.geometry, view)]
    for lane in lanes:
        fill(ax, lane.geometry, 1.3, facecolors="none", edgecolors=[palette.LANE], linewidths=0.9)
        cx, cy = shapely.get_coordinates(shapely.point_on_surface(shapely.intersection(lane.geometry, view)))[0]
        b = shapely.bounds(lane.geometry)
        length = 0.15 * max(b[2] - b[0], b[3] - b[1])
        dx, dy = np.sin(np.radians(lane.orient_deg)) * length, np.cos(np.radians(lane.orient_deg)) * length
        ax.annotate("", xy=(cx + dx, cy + dy), xytext=(cx, cy), arrowprops={"arrowstyle": "-|>", "color": palette.LANE},
                    zorder=1.4)
    if lanes:
        handles.append(Line2D([], [], color=palette.LANE, marker=">", label="traffic lane (arrow: direction of traffic)"))
    edge = shapely.LineString()
    if limit:  # the water's boundary where a danger makes it, not along the edge of the area charted
        keep_off = 1.05 * (clearance_m or 0.0) + 1e-6 * _span(view)  # the water keeps the clearance from it too
        box_edge = shapely.buffer(shapely.boundary(area.coverage), keep_off)
        edge = shapely.difference(shapely.intersection(shapely.boundary(area.water), view), box_edge)
    if not shapely.is_empty(edge):
        for line in shapely.get_parts(shapely.line_merge(edge) if shapely.get_type_id(edge) == 5 else edge):
            c = shapely.get_coordinates(line)
            if len(c) >= 2:
                ax.plot(c[:, 0], c[:, 1], "-", color=palette.CLEARANCE_LIMIT, linewidth=0.6, zorder=1.5)
        kept = f" ({clearance_m:g} m)" if clearance_m is not None else ""
        handles.append(Line2D([], [], color=palette.CLEARANCE_LIMIT, linewidth=0.8,
                              label=f"limit of the water the vessel may use: the hazard clearance{kept} kept "
                                    "(routes are checked against it)"))
    return handles


def _span(view: shapely.Geometry) -> float:
    x0, y0, x1, y1 = shapely.bounds(view)
    return float(max(x1 - x0, y1 - y0))


def _soundings(ax: Any, chart: Chart, frame: LocalFrame, view: shapely.Geometry, view_ll: shapely.Geometry,
               near_xy: Sequence[npt.NDArray[np.float64]], safety_m: float, within: float) -> list[Any]:
    """The soundings near the route as depth figures: the shallowest in each patch of the view, at most
    :data:`MAX_SOUNDINGS`; bold where shallower than the safety depth."""
    from matplotlib.lines import Line2D

    lines = [shapely.linestrings(p) for p in near_xy if len(p) >= 2]
    layer = chart.layer("SOUNDG")
    if not lines or not len(layer):
        return []
    keep = shapely.intersects(layer.geometries, view_ll)
    if not keep.any():
        return []
    ll = shapely.get_coordinates(layer.geometries[keep])
    depth = layer.attribute("DEPTH")[keep]
    if len(ll) != len(depth):  # a multipoint sounding layer: no depth per point to show
        return []
    x, y = frame.to_xy(ll[:, 0], ll[:, 1])
    route = shapely.union_all(lines)
    near = shapely.dwithin(route, shapely.points(x, y), within) & np.isfinite(depth)
    if not near.any():
        return []
    x, y, depth = x[near], y[near], depth[near]
    patch = _span(view) / 45.0  # one figure a patch, the shallowest: the figures never pile up
    key = np.floor(x / patch).astype(np.int64) * 1_000_003 + np.floor(y / patch).astype(np.int64)
    order = np.lexsort((depth, key))
    first = np.r_[True, key[order][1:] != key[order][:-1]]
    pick = order[first]
    pick = pick[np.argsort(depth[pick])][:MAX_SOUNDINGS]
    for k in pick:
        shoal = depth[k] < safety_m
        note = ax.text(x[k], y[k], f"{depth[k]:.1f}" if depth[k] < 10 else f"{depth[k]:.0f}", fontsize=5.5,
                       ha="center", va="center", color="black" if shoal else palette.SOUNDING,
                       weight="bold" if shoal else "normal", zorder=1.6)
        note._usv_sounding = True
    return [Line2D([], [], color=palette.SOUNDING, marker="$7.5$", markersize=9, linestyle="",
                   label=f"soundings near the route, m (bold: under {safety_m:g} m)")]


AREA_STYLE: dict[str, dict[str, Any]] = {
    "closed": {"facecolors": [(0.8, 0.1, 0.1, 0.12)], "edgecolors": [(0.75, 0.05, 0.05, 1)], "linewidths": 0.9,
               "hatch": "xx"},
    "avoid": {"facecolors": [(1, 1, 1, 0)], "edgecolors": [(0.95, 0.5, 0.0, 1)], "linewidths": 0.9,
              "linestyles": "--"},
    "caution": {"facecolors": [(1.0, 0.85, 0.0, 0.18)], "edgecolors": [(0.8, 0.62, 0.0, 1)], "linewidths": 1.2,
                "linestyles": ":"},
}
