"""
Pictures: the hex environment model (paper Fig. 4), routes over the chart
(Fig. 12 and 14) and the ACO convergence curve (Fig. 15).

The only module that imports matplotlib; every picture is written atomically.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.atomic import atomic_path
from usvmission.output import chartbase, palette
from usvmission.output.chartbase import (
    Arrow,
    Drawing,
    Fill,
    Key,
    Label,
    Lines,
    area_drawing,
    chart_base,
)
from usvmission.vessel import VesselProfile

if TYPE_CHECKING:
    from usvmission.charts.chart import Chart
    from usvmission.grid.model import Model
    from usvmission.routing.check import CheckReport

#: Cells drawn one hexagon each up to this count; above it, a raster of ``_RASTER_PX`` pixels a side.
_MAX_POLYGONS = 20_000
_RASTER_PX = 1600


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _polygon_paths(geom: shapely.Geometry) -> list[Any]:
    """A matplotlib Path per polygon of ``geom`` (any collection or array), its holes kept as holes."""
    from matplotlib.path import Path

    paths = []
    for poly in shapely.orient_polygons(chartbase.polygons(geom)):  # holes wound against the shell: left unfilled
        verts, codes = [], []
        rings = (shapely.get_exterior_ring(poly),
                 *shapely.get_interior_ring(poly, range(shapely.get_num_interior_rings(poly))))
        for ring in rings:
            c = shapely.get_coordinates(ring)
            if len(c) < 3:
                continue
            verts.append(c)
            codes.append(np.r_[Path.MOVETO, np.full(len(c) - 2, Path.LINETO), Path.CLOSEPOLY])
        if verts:
            paths.append(Path(np.concatenate(verts), np.concatenate(codes).astype(np.uint8)))
    return paths


def _fill(ax: Any, f: Fill) -> None:
    from matplotlib.collections import PathCollection

    paths = _polygon_paths(f.geometry)
    if paths:
        ax.add_collection(PathCollection(paths, facecolors=[f.face], edgecolors=[f.edge] if f.edge else "none",
                                         linewidths=f.width, zorder=f.zorder, hatch=f.hatch, linestyles=f.style))


def _key(k: Key) -> Any:
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    if k.kind == "line":
        style: Any = k.style or "none"
        return Line2D([], [], color=k.edge, linestyle=style, marker=k.marker or None,
                      markersize=9 if k.marker.startswith("$") else 6, linewidth=k.width, label=k.label)
    return Patch(facecolor=k.face, edgecolor=k.edge, hatch=k.hatch, label=k.label)


def _render(ax: Any, drawing: Drawing) -> list[Any]:
    """Draw a :class:`~usvmission.output.chartbase.Drawing`; its legend handles."""
    for item in drawing.items:
        if isinstance(item, Fill):
            _fill(ax, item)
        elif isinstance(item, Lines):
            for c in item.coords:
                ax.plot(c[:, 0], c[:, 1], item.style, color=item.colour, linewidth=item.width, zorder=item.zorder)
        elif isinstance(item, Label):
            note = ax.text(item.x, item.y, item.text, fontsize=5.5, ha="center", va="center", color=item.colour,
                           weight="bold" if item.bold else "normal", zorder=item.zorder)
            note._usv_sounding = item.tag == "sounding"
        elif isinstance(item, Arrow):
            ax.annotate("", xy=item.end, xytext=item.start, arrowprops={"arrowstyle": "-|>", "color": item.colour},
                        zorder=item.zorder)
    return [_key(k) for k in drawing.keys]


def _plain(ax: Any, geom: shapely.Geometry, face: Any, zorder: float, edge: Any = None, width: float = 0.0) -> bool:
    """Fill ``geom`` (holes kept); whether it had any polygon."""
    f = Fill(geom, face, edge, width, zorder)
    _fill(ax, f)
    return bool(chartbase.polygons(geom).size)


def _cell_regions(ax: Any, model: Model) -> list[Any]:
    """Where each chart cell governs the quilt (band, scale), where more than one governs the model's box."""
    from matplotlib.lines import Line2D

    chart = model.chart
    if len(chart.regions) <= 1:
        return []
    palette_by_band = {1: (0.3, 0.3, 0.3), 2: (0.4, 0.2, 0.6), 3: (0.1, 0.4, 0.7), 4: (0.0, 0.55, 0.45),
                       5: (0.6, 0.35, 0.0), 6: (0.7, 0.1, 0.4)}
    window = shapely.box(*model.grid.bounds())
    drawn = 0
    for info, region in zip(chart.cells, chart.regions):
        plane = shapely.intersection(model.frame.geometry_to_xy(region), window)
        if shapely.is_empty(plane):
            continue
        drawn += 1
        colour = palette_by_band.get(info.band, (0.2, 0.2, 0.2))
        for poly in chartbase.polygons(plane):
            ring = shapely.get_coordinates(shapely.get_exterior_ring(poly))
            ax.plot(ring[:, 0], ring[:, 1], "-.", color=colour, linewidth=1.2, zorder=3)
        px, py = shapely.get_coordinates(shapely.point_on_surface(plane))[0]
        label = f"{info.name.removesuffix('.000')}: band {info.band or '?'}" + (f", 1:{info.scale:,}" if info.scale else "")
        note = ax.annotate(label, (px, py), xytext=(4, 4), textcoords="offset points", fontsize=7, color=colour,
                           bbox={"boxstyle": "round", "fc": (1, 1, 1, 0.7), "ec": colour, "lw": 0.5}, zorder=6)
        note._usv_label = True
    if drawn <= 1:
        return []
    return [Line2D([], [], color=(0.2, 0.2, 0.2), linestyle="-.", label="where each cell governs (band, scale)")]


#: Why a cell is unnavigable, with its colour and legend text (the cell's centre decides); grid pictures only.
UNNAVIGABLE = (
    ("outside", palette.NO_CHART, "unnavigable cell: no chart covers it"),
    ("land", palette.LAND, "unnavigable cell: land"),
    ("shallow", palette.SHALLOW, "unnavigable cell: shallower than draft + under-keel, or no depth charted"),
    ("clearance", palette.CELL_CLEARANCE, "unnavigable cell: within the hazard clearance, a closed area or a touched "
                                          "hazard"),
    ("box", palette.OUTSIDE_BOX, "outside the area modelled (the chart goes on)"),
)


def unnavigable_kind(model: Model, x: npt.NDArray[np.float64], y: npt.NDArray[np.float64]) -> npt.NDArray[np.int8]:
    """Index into :data:`UNNAVIGABLE` of why the point (a cell centre) is unnavigable, by the chart's geometry."""
    area = model.area
    for geom in (area.coverage, area.land, area.deep):
        shapely.prepare(geom)
    kind = np.full(x.shape, 3, dtype=np.int8)
    deep = shapely.contains_xy(area.deep, x, y)
    kind[~deep] = 2
    kind[shapely.contains_xy(area.land, x, y)] = 1
    outside = ~shapely.contains_xy(area.coverage, x, y)
    if outside.any():  # beyond the model's box, or beyond every chart: the chart's own coverage tells them apart
        charted = shapely.contains_xy(model.frame.geometry_to_xy(model.chart.coverage()), x[outside], y[outside])
        kind[np.flatnonzero(outside)] = np.where(charted, 4, 0)
    return kind


def _colours(weight: npt.NDArray[np.float64], navigable: npt.NDArray[np.bool_],
             kind: npt.NDArray[np.int8] | None = None) -> npt.NDArray[np.float64]:
    """RGBA per cell: light blue shaded darker by eq. (2) weight; unnavigable cells by why (``UNNAVIGABLE``)."""
    shade = np.clip((weight - 1.0) / 9.0, 0, 1)
    out = np.empty((weight.size, 4))
    base = palette.CELL_NAVIGABLE
    out[:, 0] = base[0] - 0.55 * shade
    out[:, 1] = base[1] - 0.55 * shade
    out[:, 2] = base[2] - 0.35 * shade
    out[:, 3] = 1.0
    if kind is None:
        out[~navigable] = UNNAVIGABLE[3][1]
        return out
    colours = np.array([c for _, c, _ in UNNAVIGABLE])
    out[~navigable] = colours[kind[~navigable]]
    return out


def _cells(ax: Any, model: Model) -> set[int]:
    """
    The cells: one hexagon each on small grids (like the paper's Fig. 4); above ``_MAX_POLYGONS`` a raster at
    screen resolution (each pixel coloured by the cell under its centre), so the cost follows the picture's
    pixels, not the cell count. The kinds of unnavigable cell drawn.
    """
    from matplotlib.collections import PolyCollection

    grid, env = model.grid, model.env
    table = env.cost_table
    if grid.size <= _MAX_POLYGONS:
        rows, cols = np.indices(grid.shape)
        cx, cy = grid.centre(rows.ravel(), cols.ravel())
        nav = env.navigable.ravel()
        kind = np.zeros(nav.shape, dtype=np.int8)
        kind[~nav] = unnavigable_kind(model, cx[~nav], cy[~nav])
        colours = _colours(table[env.cost_class.ravel()], nav, kind)
        off = grid.vertex_offsets()
        verts = np.stack([cx[:, None] + off[None, :, 0], cy[:, None] + off[None, :, 1]], axis=-1)
        ax.add_collection(PolyCollection(list(verts), facecolors=colours, edgecolors=(0.6, 0.65, 0.7, 0.5),
                                         linewidths=0.15))
        return {int(k) for k in np.unique(kind[~nav])}
    x0, y0, x1, y1 = grid.bounds()
    wide = (x1 - x0) >= (y1 - y0)
    nx = _RASTER_PX if wide else max(1, int(_RASTER_PX * (x1 - x0) / (y1 - y0)))
    ny = _RASTER_PX if not wide else max(1, int(_RASTER_PX * (y1 - y0) / (x1 - x0)))
    xs = x0 + (np.arange(nx) + 0.5) * (x1 - x0) / nx
    ys = y1 - (np.arange(ny) + 0.5) * (y1 - y0) / ny
    gx, gy = np.meshgrid(xs, ys)
    r, c = grid.cell_of(gx.ravel(), gy.ravel())
    inside = (r >= 0) & (r < grid.nrows) & (c >= 0) & (c < grid.ncols)
    image = np.zeros((nx * ny, 4))
    ri, ci = r[inside], c[inside]
    nav = env.navigable[ri, ci]
    kind = np.zeros(nav.shape, dtype=np.int8)
    px, py = gx.ravel()[inside], gy.ravel()[inside]
    kind[~nav] = unnavigable_kind(model, px[~nav], py[~nav])
    image[inside] = _colours(table[env.cost_class[ri, ci]], nav, kind)
    ax.imshow(image.reshape(ny, nx, 4), extent=(x0, x1, y0, y1), origin="upper", interpolation="nearest", zorder=0)
    return {int(k) for k in np.unique(kind[~nav])}


def model_view(model: Model) -> tuple[float, float, float, float]:
    """
    What a picture of the model shows: the grid's box, less any strip beyond every chart that only the cells'
    overhang reaches (half a cell at the chart's edge is not worth a "no chart" band).
    """
    x0, y0, x1, y1 = model.grid.bounds()
    cx0, cy0, cx1, cy1 = (float(v) for v in shapely.bounds(model.frame.geometry_to_xy(model.chart.coverage())))
    side = model.grid.side * 1.01
    return (cx0 if 0 < cx0 - x0 <= side else x0, cy0 if 0 < cy0 - y0 <= side else y0,
            cx1 if 0 < x1 - cx1 <= side else x1, cy1 if 0 < y1 - cy1 <= side else y1)


def _model_base(ax: Any, model: Model, near_xy: Sequence[npt.NDArray[np.float64]] = ()) -> list[Any]:
    """The ENC-like base under a model's box (:func:`~usvmission.output.chartbase.draw_chart_base`), and the
    cells' regions; its legend entries."""
    v = model.vessel
    unit_m = 1.0 if model.frame.unit == "m" else 111_320.0
    drawing = chart_base(model.chart, model.frame, model_view(model), v.required_depth_m, model.area, near_xy,
                         v.hazard_clearance_m, unit_m)
    return _render(ax, drawing) + _cell_regions(ax, model)


def _nice_length_m(span_m: float) -> float:
    """A round scale-bar length near a fifth of the span: 1, 2 or 5 times a power of ten metres."""
    target = max(span_m / 5.0, 1e-9)
    power = 10.0 ** np.floor(np.log10(target))
    return float(max(m * power for m in (1, 2, 5) if m * power <= target) if target >= power else power)


def lat_text(lat: float, digits: int = 4) -> str:
    """``47.3000 N`` / ``32.4800 S``."""
    return f"{abs(lat):.{digits}f} {'N' if lat >= 0 else 'S'}"


def lon_text(lon: float, digits: int = 4) -> str:
    """``122.4526 W`` / ``112.6630 E``."""
    return f"{abs(lon):.{digits}f} {'E' if lon >= 0 else 'W'}"


def _degree_step(span_deg: float) -> float:
    """A round tick step giving 3-7 ticks over the span (1, 2 or 5 times a power of ten degrees)."""
    target = max(span_deg / 5.0, 1e-7)
    power = 10.0 ** np.floor(np.log10(target))
    return float(min((m * power for m in (1, 2, 5, 10)), key=lambda v: abs(v - target)))


def latlon_ticks(ax: Any, frame: Any) -> None:
    """
    Latitude and longitude ticks with hemisphere letters on a map in ``frame`` (metric or degrees): round values
    placed where they fall along the view's middle line (in a transverse Mercator frame, north up, meridians and
    parallels are straight and square to within a fraction of a cell over a chart).
    """
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    xm, ym = (x0 + x1) / 2, (y0 + y1) / 2
    lon0, latm = frame.to_lonlat(x0, ym)
    lon1, _ = frame.to_lonlat(x1, ym)
    lonm, lat0 = frame.to_lonlat(xm, y0)
    _, lat1 = frame.to_lonlat(xm, y1)
    for axis, lo, hi, fixed, is_lon in ((ax.xaxis, float(lon0), float(lon1), float(latm), True),
                                        (ax.yaxis, float(lat0), float(lat1), float(lonm), False)):
        step = _degree_step(abs(hi - lo))
        digits = max(0, int(-np.floor(np.log10(step)))) if step < 1 else 0
        values = np.arange(np.ceil(min(lo, hi) / step) * step, max(lo, hi) + 1e-12, step)
        if is_lon:
            pos = frame.to_xy(values, np.full(values.shape, fixed))[0]
            labels = [lon_text(float(v), digits) for v in values]
        else:
            pos = frame.to_xy(np.full(values.shape, fixed), values)[1]
            labels = [lat_text(float(v), digits) for v in values]
        axis.set_ticks(np.asarray(pos, dtype=float), labels)
    ax.tick_params(labelsize=7)
    ax.set_xlabel("longitude")
    ax.set_ylabel("latitude")


def _scale_and_north(ax: Any) -> None:
    """A scale bar and a north arrow (a metric frame's +y is true north)."""
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    x0, x1 = ax.get_xlim()
    length = _nice_length_m(x1 - x0)
    text = f"{length / 1000:g} km" if length >= 1000 else f"{length:g} m"
    ax.add_artist(AnchoredSizeBar(ax.transData, length, text, "lower left", pad=0.6, frameon=True, size_vertical=0))
    ax.annotate("N", xy=(0.96, 0.97), xytext=(0.96, 0.88), xycoords="axes fraction", ha="center", va="center",
                fontsize=11, weight="bold", arrowprops={"arrowstyle": "-|>", "color": "black"}, zorder=20,
                bbox={"boxstyle": "round,pad=0.2", "fc": (1, 1, 1, 0.85), "ec": "none"})


def _map_furniture(ax: Any, model: Model) -> None:
    """Latitude/longitude ticks with hemisphere letters; on a metric grid also a scale bar and a north arrow."""
    latlon_ticks(ax, model.frame)
    if model.frame.unit == "m":
        _scale_and_north(ax)


def place_labels(ax: Any, texts: Sequence[Any]) -> None:
    """
    Move annotation labels (offset-point annotations) so that no two boxes overlap: each tries a ring of offsets
    round its point, nearest first, and keeps the first that overlaps no label already placed.
    """
    if not texts:
        return
    fig = ax.figure
    renderer = fig.canvas.get_renderer()
    placed: list[Any] = []
    tries = [(4, 4), (4, -12), (-4, 4), (-4, -12), (4, 16), (-4, 16), (4, -24), (-4, -24), (14, 28), (-14, 28),
             (14, -36), (-14, -36), (24, 40), (-24, 40), (24, -48), (-24, -48)]
    for text in texts:
        for dx, dy in tries:
            text.set_position((dx, dy))
            text.set_horizontalalignment("left" if dx >= 0 else "right")
            box = text.get_window_extent(renderer).padded(2.0)
            if not any(box.overlaps(other) for other in placed):
                break
        placed.append(text.get_window_extent(renderer).padded(2.0))


def _legend(ax: Any, handles: Sequence[Any]) -> None:
    """The legend under the map, in two columns (it never covers a route point): only what the picture shows."""
    seen: set[str] = set()
    unique = [h for h in handles if not (h.get_label() in seen or seen.add(h.get_label()))]  # type: ignore[func-returns-value]
    ax.legend(handles=unique, loc="upper center", bbox_to_anchor=(0.5, -0.1), borderaxespad=0.0, fontsize=7,
              ncol=2, framealpha=0.95)


def _save(fig: Any, path: str | Path) -> None:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, bbox_inches="tight", format="png")
    _plt().close(fig)


def _finish(fig: Any, ax: Any, model: Model, path: str | Path, title: str, extra: Sequence[Any] = (),
            cells: bool = False, view: tuple[float, float, float, float] | None = None) -> None:
    b = view if view is not None else model.grid.bounds() if cells else model_view(model)
    ax.set_xlim(b[0], b[2])
    ax.set_ylim(b[1], b[3])
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    _map_furniture(ax, model)
    _legend(ax, extra)
    place_labels(ax, [t for t in ax.texts if getattr(t, "_usv_label", False)])
    _save(fig, path)


def fleet_picture(model: Model, path: str | Path, boats: Sequence[tuple[str, npt.NDArray[np.float64]]],
                  nearest: tuple[tuple[float, float], tuple[float, float], str] | None = None, title: str = "") -> None:
    """
    A fleet's plan over the chart: each boat's route in its own colour from its labelled start, and the two places
    where the nearest two boats are at the moment they are nearest, joined and labelled.
    """
    from matplotlib.lines import Line2D

    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 9))
    extra = _model_base(ax, model, [xy for _, xy in boats])
    for k, (name, xy) in enumerate(boats):
        colour = palette.BOATS[k % len(palette.BOATS)]
        extra.append(Line2D([], [], color=colour, linewidth=1.6, label=f"boat {name}"))
        ax.plot(xy[:, 0], xy[:, 1], "-", color=colour, linewidth=1.6, zorder=5)
        ax.plot([xy[0, 0]], [xy[0, 1]], "o", color=colour, markersize=6, zorder=6)
        label = ax.annotate(name, (xy[0, 0], xy[0, 1]), xytext=(4, 4), textcoords="offset points", fontsize=8,
                            weight="bold", bbox={"boxstyle": "round,pad=0.15", "fc": (1, 1, 1, 0.75), "ec": "none"},
                            zorder=7)
        label._usv_label = True
    if nearest is not None:
        (xa, ya), (xb, yb), text = nearest
        extra.append(Line2D([], [], color=palette.NEAREST, linestyle="--", marker="x", label="nearest two boats come"))
        ax.plot([xa, xb], [ya, yb], "--x", color=palette.NEAREST, linewidth=1.0, markersize=6, zorder=6)
        label = ax.annotate(text, ((xa + xb) / 2, (ya + yb) / 2), xytext=(6, -12), textcoords="offset points",
                            fontsize=7, bbox={"boxstyle": "round,pad=0.15", "fc": (1, 1, 1, 0.8), "ec": "none"}, zorder=7)
        label._usv_label = True
    xy = np.vstack([p for _, p in boats]) if boats else np.zeros((0, 2))
    view = None
    if len(xy):  # the boats' water, a fifth of its size around it (a square at least 400 m)
        (x0, y0), (x1, y1) = xy.min(axis=0), xy.max(axis=0)
        half = max(x1 - x0, y1 - y0, 400.0) * 0.6
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        view = (cx - half, cy - half, cx + half, cy + half)
    _finish(fig, ax, model, path, title, extra, view=view)


def grid_picture(model: Model, path: str | Path) -> None:
    """The labelled, weighted hex grid with the chart's land on top (paper Fig. 4)."""
    from matplotlib.patches import Patch

    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 9))
    env = model.env
    kinds = _cells(ax, model)
    handles: list[Any] = [Patch(facecolor=palette.CELL_NAVIGABLE, edgecolor=(0.6, 0.65, 0.7),
                                label="navigable cell (darker: higher eq. 2 weight)")]
    handles += [Patch(facecolor=UNNAVIGABLE[k][1], edgecolor=(0.6, 0.65, 0.7), label=UNNAVIGABLE[k][2])
                for k in sorted(kinds)]
    if _plain(ax, model.area.land, (*palette.LAND[:3], 0.85), 1.0, palette.LAND_EDGE, 0.5):
        handles.append(Patch(facecolor=palette.LAND, edgecolor=palette.LAND_EDGE, label="land (the chart's outline)"))
    view = shapely.box(*model.grid.bounds())
    handles += _render(ax, area_drawing(model.area, view, model.vessel.hazard_clearance_m, limit=False))
    handles += _cell_regions(ax, model)
    nav = int(env.navigable.sum())
    _finish(fig, ax, model, path, f"{model.grid.size} cells, {nav} navigable; shade = weight (eq. 2)", handles, True)


def route_picture(
    model: Model,
    path: str | Path,
    paths_xy: Sequence[npt.NDArray[np.float64]],
    raw_xy: Sequence[npt.NDArray[np.float64]] = (),
    labels: Sequence[tuple[str, float, float]] = (),
    title: str = "",
    fences: Sequence[tuple[npt.NDArray[np.float64], bool]] = (),
    items_xy: npt.NDArray[np.float64] | None = None,
) -> None:
    """Chart, unnavigable cells, raw cell paths dotted, smoothed paths solid, labelled points, fences, a legend."""
    from matplotlib.lines import Line2D

    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 9))
    extra = _model_base(ax, model, paths_xy)
    extra.append(Line2D([], [], color=palette.ROUTE, linewidth=1.6, marker=".", label="smoothed route (waypoints)"))
    if raw_xy:
        extra.append(Line2D([], [], color=palette.RAW_PATH, linestyle=":", label="raw cell path (A*)"))
    kinds = {inclusion for _, inclusion in fences}
    if True in kinds:
        extra.append(Line2D([], [], color=palette.FENCE_IN, label="inclusion fence"))
    if False in kinds:
        extra.append(Line2D([], [], color=palette.FENCE_OUT, linestyle="--", label="exclusion fence"))
    if items_xy is not None and len(items_xy):
        extra.append(Line2D([], [], color=palette.ITEMS, marker="x", linestyle="", label="mission items"))
    if labels:
        extra.append(Line2D([], [], color="black", marker="o", linestyle="", label="start, task points, goal"))
    for raw in raw_xy:
        ax.plot(raw[:, 0], raw[:, 1], ":", color=palette.RAW_PATH, linewidth=1.0, zorder=4)
    for line in paths_xy:
        ax.plot(line[:, 0], line[:, 1], "-", color=palette.ROUTE, linewidth=1.6, zorder=5)
        ax.plot(line[:, 0], line[:, 1], ".", color=palette.ROUTE_POINTS, markersize=3, zorder=5)
    for ring, inclusion in fences:
        closed = np.vstack([ring, ring[:1]])
        ax.plot(closed[:, 0], closed[:, 1], "-" if inclusion else "--",
                color=palette.FENCE_IN if inclusion else palette.FENCE_OUT, linewidth=0.9, zorder=4)
    if items_xy is not None and len(items_xy):
        ax.plot(items_xy[:, 0], items_xy[:, 1], "x", color=palette.ITEMS, markersize=3, zorder=5)
    for text, x, y in labels:
        ax.plot([x], [y], "o", color="black", markersize=5, zorder=6)
        label = ax.annotate(text, (x, y), xytext=(4, 4), textcoords="offset points", fontsize=8, weight="bold",
                            bbox={"boxstyle": "round,pad=0.15", "fc": (1, 1, 1, 0.75), "ec": "none"}, zorder=7)
        label._usv_label = True
    _finish(fig, ax, model, path, title, extra)


def check_picture(report: CheckReport, path: str | Path, title: str = "", chart: Chart | None = None,
                  vessel: VesselProfile | None = None) -> None:
    """
    The checked route over the chart, each alarm marked and numbered: with ``chart`` and ``vessel`` on the
    ENC-like base (depth shades, soundings near the route, the limit the check judged by), else on the check's
    own navigable area.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 9))
    area = report.area
    xy = report.route_xy
    pad = max(float(np.ptp(xy[:, 0])), float(np.ptp(xy[:, 1])), 200.0) * 0.15
    view = (float(xy[:, 0].min()) - pad, float(xy[:, 1].min()) - pad, float(xy[:, 0].max()) + pad,
            float(xy[:, 1].max()) + pad)
    extra: list[Any] = []
    if chart is not None:
        v = vessel or VesselProfile()
        extra += _render(ax, chart_base(chart, report.frame, view, v.required_depth_m, area, [xy], v.hazard_clearance_m))
    elif area is not None:
        _plain(ax, area.coverage, palette.SHALLOW, 0.6)
        _plain(ax, area.deep, palette.DEEP, 0.7)
        _plain(ax, area.land, palette.LAND, 1.0, palette.LAND_EDGE, 0.5)
        extra += [Patch(facecolor=palette.DEEP, label="deep enough (the safety contour's safe side)"),
                  Patch(facecolor=palette.SHALLOW, label="shallower than draft + under-keel"),
                  Patch(facecolor=palette.LAND, edgecolor=palette.LAND_EDGE, label="land"),
                  *_render(ax, area_drawing(area, shapely.box(*view), None))]
    for track in report.sailed_xy:  # the turns as the check judged them sailed
        ax.plot(track[:, 0], track[:, 1], "-", color=palette.SAILED, linewidth=0.7, zorder=4.5)
    if len(report.sailed_xy):
        extra.append(Line2D([], [], color=palette.SAILED, linewidth=0.7, label="the path as sailed at the turn radius "
                                                                              "(cutting and overshooting each turn)"))
    ax.plot(xy[:, 0], xy[:, 1], "-", color=palette.ROUTE, linewidth=1.4, marker=".", markersize=4, zorder=5)
    extra.append(Line2D([], [], color=palette.ROUTE, marker=".", label="route checked (arrows: direction of travel)"))
    labels: list[Any] = []
    for k in range(len(xy) - 1):  # direction of travel at each leg's middle
        (ax0, ay0), (bx, by) = xy[k], xy[k + 1]
        if np.hypot(bx - ax0, by - ay0) > 0:
            ax.annotate("", xy=(ax0 + 0.55 * (bx - ax0), ay0 + 0.55 * (by - ay0)),
                        xytext=(ax0 + 0.45 * (bx - ax0), ay0 + 0.45 * (by - ay0)),
                        arrowprops={"arrowstyle": "-|>", "color": palette.ROUTE, "lw": 1.2}, zorder=5)
    names = report.point_names or [("start" if k == 0 else f"WP{k}") for k in range(len(xy))]
    for (x, y), name in zip(xy, names):
        note = ax.annotate(name, (float(x), float(y)), xytext=(4, 4), textcoords="offset points", fontsize=7,
                           color=palette.ROUTE_POINTS, zorder=7,
                           bbox={"boxstyle": "round,pad=0.15", "fc": (1, 1, 1, 0.7), "ec": "none"})
        labels.append(note)
    alarms = report.alarms
    for k, f in enumerate(alarms, 1):
        x, y = report.frame.to_xy(f.lon_deg, f.lat_deg)
        ax.plot([x], [y], "o", markersize=10, markerfacecolor="none", markeredgecolor=palette.ALARM,
                markeredgewidth=2.0, zorder=6)
        labels.append(ax.annotate(str(k), (float(x), float(y)), xytext=(5, 5), textcoords="offset points", fontsize=8,
                                  weight="bold", color=palette.ALARM, zorder=7,
                                  bbox={"boxstyle": "round,pad=0.1", "fc": (1, 1, 1, 0.85), "ec": palette.ALARM,
                                        "lw": 0.5}))
    if alarms:
        extra.append(Line2D([], [], color=palette.ALARM, marker="o", markerfacecolor="none", markeredgewidth=2.0,
                            linestyle="", label="alarm (numbered as in the report)"))
    ax.set_xlim(view[0], view[2])
    ax.set_ylim(view[1], view[3])
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    latlon_ticks(ax, report.frame)
    _scale_and_north(ax)
    _legend(ax, extra)
    place_labels(ax, labels)
    _save(fig, path)


def convergence_picture(path: str | Path, history: Sequence[float], title: str = "ACO convergence",
                        rho: Sequence[float] = (), unit: str = "nmi", iteration_best: Sequence[float] = (),
                        iteration_mean: Sequence[float] = (), flown: tuple[str, float] | None = None) -> None:
    """
    Best tour length so far per iteration (paper Fig. 15), with the colony itself (each iteration's best ant and
    its mean ant, which show the colony converging even when the best is found early) and rho of eq. (25).
    ``flown``: where another solver's tour is the one flown, its name and length, drawn as the line to compare with.
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    it = np.arange(1, len(history) + 1)
    if iteration_mean:
        ax.plot(it, iteration_mean, "-", color=(0.6, 0.75, 0.9), lw=1, label="iteration mean ant")
    if iteration_best:
        ax.plot(it, iteration_best, "-", color=(0.3, 0.55, 0.85), lw=1, label="iteration best ant")
    ax.plot(it, history, "-", color=(0.1, 0.3, 0.7), lw=2, label="best so far")
    if flown is not None:
        ax.axhline(flown[1], color=(0.2, 0.6, 0.2), lw=1.2, ls="-.", label=f"the tour flown ({flown[0]} solver)")
    ax.set_xlabel("iteration (colony cycle)")
    ax.set_ylabel(f"tour length ({unit})")
    if rho:
        ax2 = ax.twinx()
        ax2.plot(np.arange(1, len(rho) + 1), rho, "--", color=(0.8, 0.4, 0.1), label="rho (eq. 25)")
        ax2.set_ylabel("evaporation rate rho (eq. 25, no unit)")
        ax2.set_ylim(0, 0.55)
        lines = ax.get_lines() + ax2.get_lines()
        ax.legend(lines, [ln.get_label() for ln in lines], loc="upper right", fontsize=7)
    elif iteration_mean or iteration_best or flown is not None:
        ax.legend(loc="upper right", fontsize=7)
    ax.set_title(title, fontsize=8, wrap=True)
    ax.grid(alpha=0.3)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, bbox_inches="tight", format="png")
    plt.close(fig)


#: Fills of the uncovered parts of a survey area, one per cause (translucent, over the chart's own colours).
_UNCOVERED_COLOURS = ((0.35, 0.35, 0.35, 0.35), (0.55, 0.35, 0.1, 0.5), (1.0, 0.55, 0.0, 0.5),
                      (0.85, 0.1, 0.1, 0.5), (1.0, 0.85, 0.0, 0.5), (0.9, 0.2, 0.8, 0.55))


def survey_picture(model: Model, path: str | Path, polygon_xy: npt.NDArray[np.float64] | shapely.Geometry,
                   lines_xy: Sequence[npt.NDArray[np.float64]], path_xy: npt.NDArray[np.float64],
                   uncovered: Sequence[tuple[str, Any]] = (), title: str = "") -> None:
    """
    A survey over the chart: the area's outline, its lines, the transits between them and what is not covered,
    coloured by why (``uncovered``: (cause, geometry) pairs, :func:`~usvmission.routing.survey.uncovered_parts`).
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 9))
    extra = _model_base(ax, model, [path_xy])
    for k, (cause, geom) in enumerate(uncovered):
        if shapely.is_empty(geom):
            continue
        colour = _UNCOVERED_COLOURS[k % len(_UNCOVERED_COLOURS)]
        _plain(ax, geom, colour, 2.0)
        extra.append(Patch(facecolor=colour, label=f"not covered: {cause} ({float(shapely.area(geom)) / 1e4:.2f} ha)"))
    outline = shapely.Polygon(polygon_xy) if isinstance(polygon_xy, np.ndarray) else polygon_xy
    for ring in shapely.get_rings(chartbase.polygons(outline)):  # every part's outline and its holes'
        c = shapely.get_coordinates(ring)
        ax.plot(c[:, 0], c[:, 1], "-", color=palette.SURVEY_AREA, linewidth=1.2, zorder=4)
    ax.plot(path_xy[:, 0], path_xy[:, 1], "--", color=palette.TRANSIT, linewidth=0.7, zorder=4)
    for line in lines_xy:
        ax.plot(line[:, 0], line[:, 1], "-", color=palette.SURVEY_LINE, linewidth=1.1, zorder=5)
    ax.plot([path_xy[0, 0]], [path_xy[0, 1]], "o", color="black", markersize=5, zorder=6)
    extra += [Line2D([], [], color=palette.SURVEY_AREA, label="survey area"),
              Line2D([], [], color=palette.SURVEY_LINE, label="survey lines (in navigable water)"),
              Line2D([], [], color=palette.TRANSIT, linestyle="--", label="transits and turns"),
              Line2D([], [], color="black", marker="o", linestyle="", label="start")]
    _finish(fig, ax, model, path, title, extra)
