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

if TYPE_CHECKING:
    from usvmission.grid.model import Model

_MAX_POLYGONS = 250_000


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _draw_geometry(ax: Any, geom: shapely.Geometry, **style: Any) -> None:
    from matplotlib.collections import PolyCollection

    polys = shapely.get_parts(np.asarray([geom], dtype=object))
    polys = polys[shapely.get_type_id(polys) == 3]
    rings = [shapely.get_coordinates(shapely.get_exterior_ring(p)) for p in polys]
    if rings:
        ax.add_collection(PolyCollection(rings, **style))


def _cells(ax: Any, model: Model, values: npt.NDArray[np.float64], navigable: npt.NDArray[np.bool_]) -> None:
    from matplotlib.collections import PolyCollection

    grid = model.grid
    rows, cols = np.indices(grid.shape)
    cx, cy = grid.centre(rows.ravel(), cols.ravel())
    shade = np.clip((values.ravel() - 1.0) / 9.0, 0, 1)
    colours = np.empty((cx.size, 4))
    colours[:] = (0.82, 0.9, 1.0, 1.0)
    colours[:, 0] = 0.82 - 0.55 * shade
    colours[:, 1] = 0.9 - 0.55 * shade
    colours[:, 2] = 1.0 - 0.35 * shade
    colours[~navigable.ravel()] = (0.08, 0.08, 0.1, 1.0)
    if grid.size <= _MAX_POLYGONS:
        off = grid.vertex_offsets()
        verts = np.stack([cx[:, None] + off[None, :, 0], cy[:, None] + off[None, :, 1]], axis=-1)
        polys = PolyCollection(list(verts), facecolors=colours, edgecolors=(0.6, 0.65, 0.7, 0.5), linewidths=0.15)
        ax.add_collection(polys)
    else:
        ax.scatter(cx, cy, c=colours, s=0.2, marker="h", linewidths=0)


def _chart_layers(ax: Any, model: Model) -> None:
    """Cells (dark unnavigable, shaded by weight), the chart's land, hazard clearances."""
    env = model.env
    _cells(ax, model, np.where(env.navigable, env.weight, 10.0), env.navigable)
    _draw_geometry(ax, model.area.land, facecolors=(0.85, 0.75, 0.55, 0.85), edgecolors=(0.4, 0.3, 0.2, 1), linewidths=0.5)
    _draw_geometry(ax, model.area.hazards, facecolors="none", edgecolors=(0.8, 0.1, 0.1, 1), linewidths=0.6)


def _finish(fig: Any, ax: Any, model: Model, path: str | Path, title: str) -> None:
    b = model.grid.bounds()
    ax.set_xlim(b[0], b[2])
    ax.set_ylim(b[1], b[3])
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(f"x ({model.frame.unit})")
    ax.set_ylabel(f"y ({model.frame.unit})")
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, bbox_inches="tight", format="png")
    _plt().close(fig)


def grid_picture(model: Model, path: str | Path) -> None:
    """The labelled, weighted hex grid with the chart's land on top (paper Fig. 4)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 9))
    env = model.env
    _chart_layers(ax, model)
    nav = int(env.navigable.sum())
    _finish(fig, ax, model, path, f"{model.grid.size} cells, {nav} navigable; dark = unnavigable, shade = weight (eq. 2)")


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
    """Chart, unnavigable cells, raw cell paths dotted, smoothed paths solid, numbered points, fences."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(9, 9))
    _chart_layers(ax, model)
    for raw in raw_xy:
        ax.plot(raw[:, 0], raw[:, 1], ":", color=(0.1, 0.5, 0.1), linewidth=1.0)
    for line in paths_xy:
        ax.plot(line[:, 0], line[:, 1], "-", color=(0.85, 0.1, 0.1), linewidth=1.6)
        ax.plot(line[:, 0], line[:, 1], ".", color=(0.5, 0.0, 0.0), markersize=3)
    for ring, inclusion in fences:
        closed = np.vstack([ring, ring[:1]])
        ax.plot(closed[:, 0], closed[:, 1], "-" if inclusion else "--",
                color=(0.1, 0.6, 0.1) if inclusion else (0.9, 0.45, 0.0), linewidth=0.9)
    if items_xy is not None and len(items_xy):
        ax.plot(items_xy[:, 0], items_xy[:, 1], "x", color=(0.1, 0.1, 0.6), markersize=3, label="mission items")
    for text, x, y in labels:
        ax.plot([x], [y], "o", color="black", markersize=5)
        ax.annotate(text, (x, y), xytext=(4, 4), textcoords="offset points", fontsize=8, weight="bold")
    _finish(fig, ax, model, path, title)


def convergence_picture(path: str | Path, history: Sequence[float], title: str = "ACO convergence",
                        rho: Sequence[float] = ()) -> None:
    """Best tour length per iteration (paper Fig. 15), with the evaporation rate of eq. (25)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(np.arange(1, len(history) + 1), history, "-", color=(0.1, 0.3, 0.7), label="best length")
    ax.set_xlabel("iteration")
    ax.set_ylabel("best tour length")
    if rho:
        ax2 = ax.twinx()
        ax2.plot(np.arange(1, len(rho) + 1), rho, "--", color=(0.8, 0.4, 0.1), label="rho (eq. 25)")
        ax2.set_ylabel("evaporation rate rho")
        ax2.set_ylim(0, 0.55)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=150, bbox_inches="tight", format="png")
    plt.close(fig)
