"""
Points are points: a mission point joins the grid by straight legs checked on the exact chart geometry.

A point is accepted when the point itself keeps the clearance by the chart's polygons
(:class:`~usvmission.routing.exact.ExactWater`), whatever its grid cell touches. :func:`anchor_point` finds the
nearest navigable cells whose centre a straight leg reaches with the clearance kept; the search starts
there and the route starts with that leg. With a berth clearance, a point alongside a pier (inside the
clearance band, outside the smaller berth clearance) first runs a straight leg out to water that keeps the
full clearance, no longer than the berth distance, and the route reports those metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.errors import BlockedPointError
from usvmission.grid.model import Model
from usvmission.routing.exact import ExactWater
from usvmission.routing.smooth import Checker

FloatArray = npt.NDArray[np.float64]
#: Rings of cells searched round a point for a cell its straight leg reaches.
ANCHOR_RINGS = 6


@dataclass(frozen=True)
class Anchor:
    """
    Where a mission point joins the grid.

    Attributes
    ----------
    cell
        The navigable cell the search starts or ends at; None when no cell near the point is reachable by a
        straight leg (a channel narrower than the cells: only the exact corridor reaches it).
    lead
        The point, then any points of the straight legs to the cell's centre (just the point when its own
        cell is navigable), in the model's plane.
    berth_m
        Metres of the lead sailed with the berth clearance only.
    """

    name: str
    lat_deg: float
    lon_deg: float
    cell: tuple[int, int] | None
    lead: FloatArray
    berth_m: float = 0.0

    @property
    def xy(self) -> FloatArray:
        """The point itself in the plane."""
        point: FloatArray = self.lead[0]
        return point

    @property
    def outer(self) -> FloatArray:
        """The last point of the lead that is not a cell's centre (where an exact corridor starts)."""
        point: FloatArray = self.lead[self.outer_index]
        return point

    @property
    def outer_index(self) -> int:
        """Index of :attr:`outer` in the lead."""
        joined = self.cell is not None and len(self.lead) > 1  # the lead ends at the cell's centre
        return len(self.lead) - (2 if joined else 1)


class ExactChecker(Checker):
    """The grid's segment test, with the exact geometry's answer where the grid's cells say no."""

    def __init__(self, model: Model) -> None:
        super().__init__(model.env)
        self.exact = model.exact

    def max_weight(self, p: FloatArray, q: FloatArray, limit: float = np.inf) -> float:
        """Highest weight the segment touches; 1.0 for a segment the grid blocks but the chart's geometry clears."""
        w = super().max_weight(p, q, limit)
        if np.isinf(w) and self.exact is not None and self.exact.leg_ok(p, q):
            return 1.0
        return w


def checker_for(model: Model) -> Checker:
    """The segment test for turns and joins: exact where the model has a metric plane."""
    return ExactChecker(model) if model.exact is not None else Checker(model.env)


def anchor_point(model: Model, name: str, lat: float, lon: float) -> Anchor:
    """
    Where a point joins the grid (with the vessel's berth clearance, if it has one, for a point alongside).

    Raises
    ------
    OutsideChartError
        The point is off the grid or the chart.
    BlockedPointError
        The point itself does not keep the clearance (or the berth clearance), with what blocks it and how far.
    """
    try:
        cell = model.check_point(name, lat, lon, explain=model.exact is None)  # else the reason is _why's
        x, y = model.frame.to_xy(lon, lat)
        return Anchor(name, lat, lon, cell, np.array([[float(x), float(y)]]))
    except BlockedPointError:
        exact = model.exact
        if exact is None:
            raise
        x, y = model.frame.to_xy(lon, lat)
        p = np.array([float(x), float(y)])
        lead = [p]
        berth = 0.0
        berth_clearance_m, berth_distance_m = model.vessel.berth_clearance_m, model.vessel.berth_distance_m
        if not exact.point_ok(p):
            out = _berth_lead(exact, p, berth_clearance_m, berth_distance_m) if berth_clearance_m else None
            if out is None:
                raise BlockedPointError(name, lat, lon, _why(model, exact, lon, lat, p, berth_clearance_m)) from None
            lead.append(out)
            berth = float(np.hypot(*(out - p)))
        cell_found = _reachable_cell(model, exact, lead[-1])
        if cell_found is not None:
            cx, cy = model.grid.centre(np.array([cell_found[0]]), np.array([cell_found[1]]))
            lead.append(np.array([float(cx[0]), float(cy[0])]))
        return Anchor(name, lat, lon, cell_found, np.array(lead), berth)


def _why(model: Model, exact: ExactWater, lon: float, lat: float, p: FloatArray, berth: float | None) -> str:
    reason = model.why_blocked(lon, lat)
    if reason.startswith("its grid cell"):  # the cell is not to blame here: name the nearest boundary and how far
        d = exact.point_clearance_m(p)
        reason = (f"{d:.1f} m from the nearest unsafe boundary (land, the safety contour, a danger or a closed area), "
                  f"inside the {exact.clearance_m:g} m clearance")
    if berth:
        reason += f" (and no straight leg of at most the berth distance reaches water with the full clearance while " \
                  f"keeping the {berth:g} m berth clearance)"
    elif exact.point_clearance_m(p) > 0:  # in free water, only too near its edge: alongside a pier, say
        reason += ("; a point alongside a pier or quay may leave or reach it by one straight leg with a smaller "
                   "clearance: --berth-clearance-m M (the spec's [vessel] berth_clearance_m)")
    return reason


def _reachable_cell(model: Model, exact: ExactWater, p: FloatArray) -> tuple[int, int] | None:
    """The nearest navigable cell whose centre a straight leg from ``p`` reaches with the clearance kept."""
    grid = model.grid
    r0, c0 = (int(v) for v in grid.cell_of(p[0], p[1]))
    rows, cols = np.mgrid[r0 - 2 * ANCHOR_RINGS : r0 + 2 * ANCHOR_RINGS + 1, c0 - 2 * ANCHOR_RINGS : c0 + 2 * ANCHOR_RINGS + 1]
    rows, cols = rows.ravel(), cols.ravel()
    on = grid.contains(rows, cols)
    rows, cols = rows[on], cols[on]
    nav = model.env.navigable[rows, cols]
    rows, cols = rows[nav], cols[nav]
    if not rows.size:
        return None
    cx, cy = grid.centre(rows, cols)
    d = np.hypot(cx - p[0], cy - p[1])
    reach = ANCHOR_RINGS * grid.side * 1.8
    for k in np.argsort(d)[:40]:
        if d[k] > reach:
            break
        if exact.leg_ok(p, np.array([cx[k], cy[k]])):
            return int(rows[k]), int(cols[k])
    return None


def _berth_lead(exact: ExactWater, p: FloatArray, berth_m: float, reach_m: float) -> FloatArray | None:
    """The nearest point with the full clearance a straight leg reaches from ``p`` keeping ``berth_m``."""
    if not exact.point_ok(p, berth_m):
        return None
    water = exact.area.water
    here = shapely.Point(float(p[0]), float(p[1]))
    if shapely.is_empty(water) or shapely.distance(water, here) > reach_m:
        return None
    near = shapely.intersection(water, shapely.buffer(here, reach_m, quad_segs=16))
    ring = shapely.get_coordinates(shapely.segmentize(shapely.boundary(near), 2.0))
    if not ring.size:
        return None
    d = np.hypot(ring[:, 0] - p[0], ring[:, 1] - p[1])
    for k in np.argsort(d)[:200]:
        q: FloatArray = ring[k] + (ring[k] - p) / max(d[k], 1e-9) * 0.5  # half a metre beyond the edge, into the water
        if d[k] + 0.5 <= reach_m and exact.point_ok(q) and exact.leg_ok(p, q, berth_m):
            return q
    return None
