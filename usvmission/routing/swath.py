"""
Depth-adaptive survey lines: spaced by the sonar's swath at the charted depth, and the seafloor they cover.

A multibeam or side-scan sonar of full swath angle ``a`` covers a strip ``w = 2 d tan(a / 2)`` wide at depth
``d``. The depth is the chart's: ``DRVAL1`` of the depth area (``DEPARE``, or dredged ``DRGARE``) a point lies in, the shallowest depth
that area promises (soundings inside it are deeper or equal by the S-57 rules). Each line is spaced from the
last by ``w (1 - overlap)`` at the shallowest depth met along either of the two lines, so neighbouring swaths
meet everywhere along them; the first and last lines lie half a swath inside the area.

The seafloor coverage of a set of lines is the share of the area's navigable water inside some line's swath,
each stretch of line taking the swath of the depth area it runs through.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely
import shapely.affinity

from usvmission.grid.model import Model

FloatArray = npt.NDArray[np.float64]
#: Lines are never laid closer than this (m), however shallow the water.
MIN_SPACING_M = 1.0
#: Pieces of line shorter than this (m) are not sailed (their water is counted uncovered).
MIN_LINE_M = 1.0


@dataclass(frozen=True)
class DepthField:
    """The charted depth areas in the model's plane: polygons, their ``DRVAL1`` (m), and a tree over them."""

    polygons: npt.NDArray[np.object_]
    depth_m: FloatArray
    tree: shapely.STRtree

    def shallowest_m(self, geom: shapely.Geometry) -> float:
        """The least charted depth along ``geom`` (NaN where no depth area meets it)."""
        hits = self.tree.query(geom, predicate="intersects")
        return float(np.nanmin(self.depth_m[hits])) if hits.size else math.nan

    def pieces(self, line: shapely.Geometry) -> list[tuple[shapely.Geometry, float]]:
        """``line`` cut by the depth areas: each stretch with the depth of the area it runs through."""
        out = []
        for k in self.tree.query(line, predicate="intersects"):
            part = shapely.intersection(line, self.polygons[k])
            if not shapely.is_empty(part) and shapely.length(part) > 0 and math.isfinite(self.depth_m[k]):
                out.append((part, float(self.depth_m[k])))
        return out


def depth_field(model: Model) -> DepthField:
    """The model's charted depth areas (``DEPARE`` and dredged ``DRGARE``) in its plane (``DRVAL1`` missing: no depth)."""
    polys, depths = [], []
    for name in ("DEPARE", "DRGARE"):
        layer = model.chart.layer(name).of_dimension(2)
        if len(layer):
            polys.append(np.asarray(shapely.make_valid(model.frame.geometry_to_xy(layer.geometries)), dtype=object))
            depths.append(layer.attribute("DRVAL1").astype(np.float64))
    geoms = np.concatenate(polys) if polys else np.empty(0, dtype=object)
    depth = np.concatenate(depths) if depths else np.empty(0)
    return DepthField(geoms, depth, shapely.STRtree(geoms))


def swath_m(depth_m: float, swath_angle_deg: float) -> float:
    """Width of the seafloor a sonar of full swath angle ``swath_angle_deg`` sees at ``depth_m``."""
    return 2.0 * depth_m * math.tan(math.radians(swath_angle_deg) / 2.0)


def lay_adaptive(region: shapely.Geometry, field: DepthField, heading_deg: float, swath_angle_deg: float,
                 overlap: float) -> list[FloatArray]:
    """Pieces of lines along ``heading_deg`` inside ``region``, each spaced by the swath at the depth it meets."""
    angle = 90.0 - heading_deg
    centre = shapely.centroid(region)
    flat = shapely.affinity.rotate(region, -angle, origin=centre)
    w, s, e, n = shapely.bounds(flat)

    def at(y: float) -> tuple[shapely.Geometry, float]:
        row = shapely.intersection(shapely.LineString([(w - 1.0, y), (e + 1.0, y)]), flat)
        if shapely.is_empty(row) or shapely.length(row) == 0:
            return row, math.inf
        back = shapely.affinity.rotate(row, angle, origin=centre)
        d = field.shallowest_m(back)
        width = swath_m(d, swath_angle_deg) * (1.0 - overlap) if math.isfinite(d) else MIN_SPACING_M
        return row, max(width, MIN_SPACING_M)

    rows: list[shapely.Geometry] = []
    y = s + MIN_SPACING_M / 2
    row, width = at(y)
    y = s + min(width, n - s) / 2 if math.isfinite(width) else y  # half a swath in from the edge
    while y < n:
        row, width = at(y)
        if not shapely.is_empty(row):
            rows.append(row)
        step = width if math.isfinite(width) else MIN_SPACING_M
        nxt, nxt_width = at(y + step)
        if math.isfinite(nxt_width):
            step = min(step, nxt_width)  # the next line's shallower water narrows the step too
        y += step
    return [xy for _, xy in row_pieces(rows, angle, centre)]


def row_pieces(rows: list[shapely.Geometry], angle_deg: float, centre: shapely.Point) -> list[tuple[int, FloatArray]]:
    """
    The line pieces of rows laid in a frame turned by ``-angle_deg`` round ``centre``, turned back: each as
    ``(row, (2, 2) ends)``, by row and then from the west end; pieces under :data:`MIN_LINE_M` are dropped.
    """
    out = []
    for k, piece in enumerate(rows):
        for part in shapely.get_parts(piece):
            if shapely.get_type_id(part) != 1 or shapely.length(part) < MIN_LINE_M:
                continue
            xy = shapely.get_coordinates(part)
            seg = np.array([xy[0], xy[-1]]) if xy[0, 0] <= xy[-1, 0] else np.array([xy[-1], xy[0]])
            back = shapely.affinity.rotate(shapely.LineString(seg), angle_deg, origin=centre)
            out.append((k, float(seg[0, 0]), shapely.get_coordinates(back)))
    out.sort(key=lambda item: (item[0], item[1]))
    return [(k, xy) for k, _, xy in out]


def one_depth_share(lines: list[FloatArray] | tuple[FloatArray, ...], field: DepthField) -> float:
    """
    How nearly the lines keep to one depth: the share of their length (length-weighted over the lines) each runs
    inside the one charted depth area it spends longest in.
    """
    total = same = 0.0
    for line in lines:
        by: dict[float, float] = {}
        for part, d in field.pieces(shapely.LineString(line)):
            by[d] = by.get(d, 0.0) + float(shapely.length(part))
        total += sum(by.values())
        same += max(by.values(), default=0.0)
    return same / max(total, 1e-9)


def swath_cover(lines: list[FloatArray] | tuple[FloatArray, ...], field: DepthField, swath_angle_deg: float) -> shapely.Geometry:
    """The seafloor some line's swath sees, each stretch of line at its own charted depth."""
    strips = []
    for line in lines:
        for part, d in field.pieces(shapely.LineString(line)):
            strips.append(shapely.buffer(part, swath_m(d, swath_angle_deg) / 2.0, cap_style="flat"))
    return shapely.union_all(strips) if strips else shapely.Polygon()


def seafloor_coverage(lines: list[FloatArray] | tuple[FloatArray, ...], region: shapely.Geometry, field: DepthField,
                      swath_angle_deg: float) -> float:
    """Share of ``region`` inside some line's swath, each stretch of line at its own charted depth."""
    seen = shapely.intersection(swath_cover(lines, field, swath_angle_deg), region)
    return float(shapely.area(seen)) / max(float(shapely.area(region)), 1e-9)
