"""
Building the environment model from charts in one call.

``build_model(chart, vessel, hex_side)`` -> :class:`Model`: the frame, the
navigable area, the grid and the labelled, weighted cells.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeVar

import numpy as np
import shapely

from usvmission.charts.chart import Chart
from usvmission.charts.navigable import NavigableArea, navigable_area
from usvmission.charts.rules import AreaPolicy
from usvmission.errors import (
    BlockedPointError,
    GridError,
    NoPathError,
    OutsideChartError,
)
from usvmission.geo import LocalFrame
from usvmission.grid.costs import EnvironmentModel, Grid, build_environment
from usvmission.grid.hexgrid import HexGrid
from usvmission.grid.memory import check_memory
from usvmission.grid.squaregrid import EQUAL_AREA_FACTOR, SquareGrid
from usvmission.kernels import preload
from usvmission.once import once
from usvmission.units import HexSide
from usvmission.vessel import VesselProfile

if TYPE_CHECKING:
    from usvmission.routing.exact import ExactWater


@dataclass(frozen=True)
class Model:
    """Everything the planner needs about the water: frame, area, grid, labels and weights."""

    chart: Chart
    vessel: VesselProfile
    area: NavigableArea
    env: EnvironmentModel
    timings_s: dict[str, float] = field(default_factory=dict, compare=False)

    @property
    def grid(self) -> Grid:
        """The grid of the environment model."""
        return self.env.grid

    @property
    def frame(self) -> LocalFrame:
        """The plane of the grid."""
        return self.area.frame

    @once
    def exact(self) -> ExactWater | None:
        """Exact clearance tests on the chart's polygons (None in a lon/lat plane, where only the grid answers)."""
        if self.frame.kind != "tmerc" or shapely.is_empty(self.area.free):
            return None
        from usvmission.routing.exact import ExactWater

        return ExactWater(self.area, self.vessel.hazard_clearance_m, max(self.vessel.buoy_keep_m, 1.0))

    def cell_of_lonlat(self, lon: float, lat: float) -> tuple[int, int]:
        """The cell holding a lon/lat point."""
        x, y = self.frame.to_xy(lon, lat)
        r, c = self.grid.cell_of(x, y)
        return int(r), int(c)

    def check_point(self, name: str, lat: float, lon: float, explain: bool = True) -> tuple[int, int]:
        """
        The cell of a mission point, checked to be navigable; without ``explain``, a blocked point's error gives
        no reason (:meth:`why_blocked` reads the features: a caller that will look closer itself skips it).

        Raises
        ------
        OutsideChartError
            The point is outside the grid or the chart's coverage.
        BlockedPointError
            The point is on land, in too shallow water or too near a hazard.
        """
        if not (math.isfinite(lat) and math.isfinite(lon)):
            raise OutsideChartError(f"{name} has a non-finite coordinate ({lat}, {lon})")
        row, col = self.cell_of_lonlat(lon, lat)
        if not self.grid.contains(row, col):
            raise OutsideChartError(f"{name} ({lat:.6f}, {lon:.6f}) is outside the chart area{self._extent_hint(lat, lon)}")
        if not self.env.navigable[row, col]:
            raise BlockedPointError(name, lat, lon, self.why_blocked(lon, lat) if explain else "")
        return row, col

    def _extent_hint(self, lat: float, lon: float) -> str:
        """The charts' extent, and the swapped pair where that would lie inside it (a LAT,LON typed as LON,LAT)."""
        try:
            w, so, e, n = (float(v) for v in shapely.bounds(self.chart.coverage()))
        except (AttributeError, ValueError):
            return ""

        def deg(v: float, pos: str, neg: str) -> str:
            return f"{abs(v):.4f} {pos if v >= 0 else neg}"

        out = (f" (the charts cover {deg(so, 'N', 'S')} to {deg(n, 'N', 'S')}, {deg(w, 'E', 'W')} to "
               f"{deg(e, 'E', 'W')})")
        if so <= lon <= n and w <= lat <= e:
            out += f"; swapped? {lon:g},{lat:g} (LAT,LON) lies inside them"
        return out

    def why_blocked(self, lon: float, lat: float) -> str:
        """
        Why a point is unnavigable, naming the feature where one is to blame.

        In order: outside the coverage, on land, inside a closed area (class, name, restriction), on or
        within the clearance of an obstacle (the nearest: class, name, rule, key attributes), in water
        shallower than required, within the clearance of land or the safety contour, or only its grid
        cell touching unnavigable area.
        """
        x, y = self.frame.to_xy(lon, lat)
        p = shapely.Point(float(x), float(y))
        area = self.area
        c = self.vessel.hazard_clearance_m
        if not shapely.covers(area.coverage, p):
            return "outside the chart coverage"
        if shapely.covers(area.land, p):
            return "on land"
        for a in area.areas:
            if a.action == "closed" and shapely.covers(a.geometry, p):
                return f"inside {a.describe()}"
        per_m = 1.0 if self.frame.kind == "tmerc" else 1.0 / 111_320.0  # plane units per metre
        near = [f for f in area.features if shapely.dwithin(f.geometry, p, self._clearance_for(f.rule) * per_m)]
        if near:
            f = min(near, key=lambda f: float(shapely.distance(f.geometry, p)))
            d = float(shapely.distance(f.geometry, p)) / per_m
            where = "on" if d == 0 else f"{d:.0f} m from"
            hint = ("; a buoy is kept the hazard clearance away unless --buoy-clearance-m (the spec's [vessel] "
                    "buoy_clearance_m) asks less" if f.rule == "floating mark" and self.vessel.buoy_clearance_m is None
                    else "")
            return f"{where} {f.describe()}, inside the {self._clearance_for(f.rule):g} m clearance{hint}"
        if not shapely.covers(area.deep, p):
            return f"charted depth is less than {self.vessel.required_depth_m:g} m (draft + under-keel clearance)"
        if not shapely.covers(area.water, p):
            return f"within the {c:g} m clearance of land, the safety contour or a closed area"
        return "its grid cell touches unnavigable area (use a smaller hex side)"

    def _clearance_for(self, rule: str) -> float:
        v = self.vessel
        return max(v.buoy_keep_m if rule == "floating mark" else v.hazard_clearance_m, 1.0)


T = TypeVar("T")
#: What builds a model: :func:`build_model`'s signature (a cache may stand in for it).
ModelBuilder = Callable[[Chart, VesselProfile, HexSide, "tuple[float, float, float, float] | None", int, AreaPolicy],
                        "Model"]
#: Least margin kept round the job's points when the grid covers only what the job needs.
MIN_MARGIN_M = 2000.0


def points_box(points_latlon: Sequence[tuple[float, float]], margin_m: float) -> tuple[float, float, float, float]:
    """The points' (W, S, E, N) box grown by ``margin_m`` on every side."""
    lats = [p[0] for p in points_latlon]
    lons = [p[1] for p in points_latlon]
    dlat = margin_m / 111_320.0
    dlon = dlat / max(math.cos(math.radians(sum(lats) / len(lats))), 0.05)
    return min(lons) - dlon, min(lats) - dlat, max(lons) + dlon, max(lats) + dlat


def build_for_points(
    chart: Chart,
    vessel: VesselProfile,
    hex_side: HexSide,
    points_latlon: Sequence[tuple[float, float]],
    attempt: Callable[[Model], T],
    bbox_lonlat: tuple[float, float, float, float] | None = None,
    square: int = 0,
    policy: AreaPolicy = AreaPolicy(),
    builder: ModelBuilder | None = None,
    margin_m: float | None = None,
) -> tuple[Model, T]:
    """
    A model covering what a job needs, and the job's result on it.

    With ``bbox_lonlat`` the grid covers that box. Without, it covers the points' box plus a margin
    (``margin_m``, by default half the box's larger span, at least 2 km and 20 cells), and the margin triples each time
    ``attempt`` finds no path, until the box holds the whole coverage; so a folder with an overview
    cell still plans a harbour route at harbour resolution.

    Raises
    ------
    NoPathError
        No path even on the whole coverage; and whatever ``attempt`` or :func:`build_model` raise.
    """
    build = builder or build_model
    if bbox_lonlat is not None:
        model = build(chart, vessel, hex_side, bbox_lonlat, square, policy)
        return model, attempt(model)
    cw, cs, ce, cn = (float(v) for v in shapely.bounds(chart.coverage()))
    lats = [p[0] for p in points_latlon]
    lons = [p[1] for p in points_latlon]
    span_m = max(max(lats) - min(lats), (max(lons) - min(lons)) * math.cos(math.radians(sum(lats) / len(lats)))) * 111_320.0
    side_m = hex_side.value * (111_320.0 if hex_side.unit == "deg" else 1.0)
    margin = max(MIN_MARGIN_M, 0.5 * span_m, 20 * side_m) if margin_m is None else margin_m
    while True:
        w, s, e, n = points_box(points_latlon, margin)
        whole = w <= cw and s <= cs and e >= ce and n >= cn
        box = (max(w, cw), max(s, cs), min(e, ce), min(n, cn))
        if not (box[0] < box[2] and box[1] < box[3]):
            box, whole = (cw, cs, ce, cn), True
        model = build(chart, vessel, hex_side, box, square, policy)
        try:
            return model, attempt(model)
        except NoPathError:
            if whole:
                raise
            margin *= 3.0


def frame_for(bbox_lonlat: tuple[float, float, float, float], hex_side: HexSide) -> LocalFrame:
    """The plane for a box: transverse Mercator in metres, or lon/lat for a degree side."""
    w, s, e, n = bbox_lonlat
    return LocalFrame((w + e) / 2, (s + n) / 2, "tmerc" if hex_side.unit == "m" else "lonlat")


def build_model(
    chart: Chart,
    vessel: VesselProfile,
    hex_side: HexSide,
    bbox_lonlat: tuple[float, float, float, float] | None = None,
    square: int = 0,
    policy: AreaPolicy = AreaPolicy(),
) -> Model:
    """
    Navigable area, grid and environment model for a chart.

    Parameters
    ----------
    bbox_lonlat
        Area to grid (west, south, east, north); the chart coverage by default.
    square
        0 for the paper's hex grid; 4 or 8 for a square grid of equal cell area
        (weights counted over 4 or 8 neighbours).
    policy
        What to do in areas with special conditions.

    Raises
    ------
    OutsideChartError, GridError
    """
    t0 = time.perf_counter()
    preload()  # the route query's kernels load from numba's cache on a thread while this model is built
    if bbox_lonlat is not None:
        w, s, e, n = bbox_lonlat
        if not all(math.isfinite(v) for v in bbox_lonlat) or not (w < e and s < n):
            raise GridError(f"bbox {bbox_lonlat} must be W,S,E,N with W < E and S < N")
    box = bbox_lonlat or tuple(float(v) for v in shapely.bounds(chart.coverage()))
    frame = frame_for(box, hex_side)  # type: ignore[arg-type]
    area = navigable_area(chart, vessel, frame, bbox_lonlat, policy)
    t1 = time.perf_counter()
    bounds = tuple(float(v) for v in shapely.bounds(area.coverage))
    if not np.all(np.isfinite(bounds)):
        raise OutsideChartError("the chart coverage is empty in this box")
    grid: Grid
    if square:
        grid = SquareGrid.covering(bounds, hex_side.value * EQUAL_AREA_FACTOR, frame)  # type: ignore[arg-type]
    else:
        grid = HexGrid.covering(bounds, hex_side.value, frame)  # type: ignore[arg-type]
    check_memory(grid.size)
    env = build_environment(area, grid, square or 8)
    t2 = time.perf_counter()
    _ = env.clear_blocks  # the segment tests' lookup layers, built once here rather than in the first query
    t3 = time.perf_counter()
    _ = env.landmarks  # on a large grid, the search's landmark fields (timed in env.timings_s), cached with the model
    timings = {"area": t1 - t0, **env.timings_s, "clear_runs": t3 - t2}
    return Model(chart, vessel, area, env, timings)
