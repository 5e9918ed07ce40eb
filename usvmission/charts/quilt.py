"""
Quilting by scale: at each place the most detailed cell whose coverage includes it governs.

Cells are ranked by compilation scale (smallest ``DSPM_CSCL`` first), then by
usage band (higher first), then by issue date (newer first), then by name, so the
answer never depends on the order the cells were given in. A source without a
band and scale (a generated chart with no ``DSID`` layer) ranks below every real
cell. Going down the ranking, each cell governs its coverage (``M_COVR``
``CATCOV`` 1) minus the coverage of every better cell; its features are clipped
to that region before use: areas and lines are cut at the region's edge, points
are kept if they lie in it or on its edge (a danger on a seam is kept). Where no
cell has coverage nothing is navigable (the merged chart's coverage is the union).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely

from usvmission.charts.chart import CellInfo, Chart, ChartLayer


def rank_key(info: CellInfo) -> tuple[float, int, int, str]:
    """Sort key: best (most detailed) first."""
    scale = float(info.scale) if info.identified else math.inf
    date = int(info.issue_date) if info.issue_date.isdigit() else 0
    return scale, -info.band, -date, info.name


def _clip_layer(layer: ChartLayer, region: shapely.Geometry) -> ChartLayer:
    if not len(layer):
        return layer
    geoms = layer.geometries
    dims = shapely.get_dimensions(geoms)
    keep = shapely.intersects(region, geoms)
    out = geoms.copy()
    cut = keep & (dims > 0) & ~shapely.covers(region, geoms)
    if cut.any():
        pieces = shapely.intersection(geoms[cut], region)
        # keep only the parts of the feature's own dimension (an area touching the edge leaves no line)
        out[cut] = [_same_dimension(p, int(d)) for p, d in zip(pieces, dims[cut])]
    keep &= ~shapely.is_empty(out)
    return layer.select(keep, out[keep])


def _same_dimension(geom: shapely.Geometry, dim: int) -> shapely.Geometry:
    parts = [p for p in shapely.get_parts(geom) if shapely.get_dimensions(p) == dim]
    if not parts:
        return shapely.Polygon() if dim == 2 else shapely.LineString()
    return parts[0] if len(parts) == 1 else (shapely.MultiPolygon(parts) if dim == 2 else shapely.MultiLineString(parts))


def governing_regions(charts: Sequence[Chart]) -> list[tuple[int, shapely.Geometry]]:
    """``(index into charts, region it governs in lon/lat)`` best first; cells wholly covered by better ones left out."""
    order = sorted(range(len(charts)), key=lambda k: rank_key(charts[k].cells[0]))
    taken = shapely.Polygon()
    out = []
    for k in order:
        cov = charts[k].coverage()
        region = shapely.difference(cov, taken) if not shapely.is_empty(taken) else cov
        if shapely.is_empty(region) or shapely.area(region) <= 1e-14:
            continue
        out.append((k, region))
        taken = shapely.union(taken, cov) if not shapely.is_empty(taken) else cov
    return out


def quilt(charts: Sequence[Chart]) -> Chart:
    """
    One chart from many cells, each used only where it is the best with coverage.

    The result's ``cells`` are the cells used, best first; ``regions`` says where each governs.
    """
    if len(charts) == 1:
        return charts[0]
    regions = governing_regions(charts)
    extent = shapely.union_all([c.coverage() for c in charts])
    notes = [n for c in charts for n in c.notes]
    used = {k for k, _ in regions}
    for k, chart in enumerate(charts):
        if k not in used:
            notes.append(f"{chart.cells[0].name} is wholly covered by more detailed cells: not used")
    for k, chart in enumerate(charts):
        if not chart.cells[0].identified and len(charts) > 1:
            notes.append(f"{chart.cells[0].name} has no DSID band and scale: it ranks below every real cell")
    parts: dict[str, list[ChartLayer]] = {}
    first = True
    for k, region in regions:
        chart = charts[k]
        for name, layer in chart.layers.items():
            parts.setdefault(name, []).append(layer if first else _clip_layer(layer, region))
        first = False
    layers = {name: concat_layers(name, ls) for name, ls in parts.items()}
    return Chart(layers, tuple(charts[k].cells[0] for k, _ in regions), tuple(notes), tuple(r for _, r in regions),
                 extent)


def merge(charts: Sequence[Chart]) -> Chart:
    """Every cell's features together, unclipped (no quilting: the old behaviour, for comparison)."""
    parts: dict[str, list[ChartLayer]] = {}
    for chart in charts:
        for name, layer in chart.layers.items():
            parts.setdefault(name, []).append(layer)
    return Chart({n: concat_layers(n, ls) for n, ls in parts.items()}, tuple(c.cells[0] for c in charts),
                 tuple(n for c in charts for n in c.notes))


def concat_layers(name: str, parts: list[ChartLayer]) -> ChartLayer:
    """One layer from the same object class of several sources."""
    if len(parts) == 1:
        return parts[0]
    geoms = np.concatenate([p.geometries for p in parts])
    keys = sorted({k for p in parts for k in p.attributes})
    attrs = {k: np.concatenate([p.attribute(k) for p in parts]) for k in keys}
    text_keys = sorted({k for p in parts for k in p.text} - set(keys))
    text = {k: np.concatenate([p.text_attribute(k) for p in parts]) for k in text_keys}
    return ChartLayer(name, geoms, attrs, text)
