"""
Survey areas: parallel lines over the navigable water inside a polygon, joined by safe transits.

What a ground station's survey pattern lays over the polygon, laid only over water the vessel may use: the
polygon is cut to the navigable area (every chart rule the router uses: depth for the draft, the clearance
from every unsafe boundary, structures, soundings, closed areas), so each line runs only in safe water and
an island, reef or concave part splits a line into the pieces either side of it. Lines are spaced
``line_spacing_m`` apart across ``heading_deg`` (``None``: the direction needing the fewest lines, then the
least length, of every 5 degrees); the pieces are sailed in turn, each from its end nearer the boat, and
joined by a straight leg where the chart's exact geometry clears it, else by the router's route.

``heading_deg = "contour"`` runs the lines along the charted depth contours instead (:func:`lay_contour`):
curves at a constant distance from the isobath with the most length inside the area, ``line_spacing_m``
apart, so each line keeps close to one depth and a sonar's swath stays nearly constant along it.

Coverage is the share of the navigable water inside the polygon lying within half a spacing of a line.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely
import shapely.affinity
import shapely.ops

from usvmission.errors import NoPathError, PlanningError
from usvmission.grid.model import Model
from usvmission.routing.anchor import anchor_point
from usvmission.routing.dubins import dubins_paths, pose_at_end, pose_at_start
from usvmission.routing.route import route_between
from usvmission.routing.sailed import SailParams, sailed_path
from usvmission.routing.swath import (
    MIN_LINE_M,
    DepthField,
    depth_field,
    lay_adaptive,
    row_pieces,
    seafloor_coverage,
    swath_cover,
    swath_m,
)

FloatArray = npt.NDArray[np.float64]


#: Straight lines are laid this far inside the navigable water's edge (the clearance boundary), so a line end is
#: never on it: the real Rover SITL, holding at a survey's last line end, drifted 0.1 m across it.
LINE_INSET_M = 0.5

#: ``heading_deg`` of lines along the depth contours.
CONTOUR = "contour"


class SurveyError(PlanningError, ValueError):
    """A survey area that cannot be surveyed (named, with the cause)."""


@dataclass(frozen=True)
class SurveyParams:
    """
    How to lay a survey.

    Parameters
    ----------
    line_spacing_m
        Distance between neighbouring lines.
    heading_deg
        Direction of the lines (degrees true, 0-180); None chooses it; ``"contour"`` lays them along the depth
        contours (:func:`lay_contour`).
    swath_angle_deg
        With it, the lines are spaced by the sonar's swath at the charted depth instead
        (:mod:`usvmission.routing.swath`); ``line_spacing_m`` is then unused.
    overlap
        Share of a swath overlapping its neighbour's (0..1), with ``swath_angle_deg``.
    lead_in_m
        A straight run-in of this length before each line, along it, where the water allows (the sensor and the
        heading settle before the line starts).
    run_out_m
        A straight run-out of this length past each line's end, along it, where the water allows (the boat
        turns after the sensor is off, not on the line).
    cross_spacing_m
        Cross lines (tie lines for the sonar's quality control) at this spacing, square to the main lines and
        sailed after them, reported apart (0: none; not with contour lines).
    perimeter
        Sail the edge of the area's navigable water first (:func:`perimeter_rings`): rings half a spacing inside
        the clearance and a spacing apart, enough to cover two turn radii from the edge, their corners rounded to
        the turn radius, so the band the parallel lines' ends leave for their turns is surveyed too.
    """

    line_spacing_m: float = 0.0
    heading_deg: float | str | None = None
    swath_angle_deg: float | None = None
    overlap: float = 0.1
    lead_in_m: float = 0.0
    run_out_m: float = 0.0
    cross_spacing_m: float = 0.0
    perimeter: bool = False

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cross_spacing_m) and self.cross_spacing_m >= 0):
            raise ValueError(f"cross_spacing_m must be >= 0, got {self.cross_spacing_m}")
        if not (math.isfinite(self.lead_in_m) and self.lead_in_m >= 0):
            raise ValueError(f"lead_in_m must be >= 0, got {self.lead_in_m}")
        if not (math.isfinite(self.run_out_m) and self.run_out_m >= 0):
            raise ValueError(f"run_out_m must be >= 0, got {self.run_out_m}")
        if self.swath_angle_deg is None and not (math.isfinite(self.line_spacing_m) and self.line_spacing_m > 0):
            raise ValueError(f"line_spacing_m must be > 0, got {self.line_spacing_m}")
        if self.swath_angle_deg is not None and not (0 < self.swath_angle_deg < 180):
            raise ValueError(f"swath_angle_deg must be between 0 and 180, got {self.swath_angle_deg}")
        if not (0 <= self.overlap < 1):
            raise ValueError(f"overlap must be in [0, 1), got {self.overlap}")
        if isinstance(self.heading_deg, str) and self.heading_deg != CONTOUR:
            raise ValueError(f"heading_deg must be degrees, 'auto' or {CONTOUR!r}, got {self.heading_deg!r}")


@dataclass(frozen=True)
class Survey:
    """
    A planned survey: its lines in sailing order and the whole path, in the model's plane, with its figures.

    ``line_points`` holds, per line, the indices in ``path_xy`` where it begins and ends.
    """

    name: str
    heading_deg: float
    lines: tuple[FloatArray, ...]
    path_xy: FloatArray
    line_length_m: float
    transit_m: float
    coverage: float
    area_m2: float
    navigable_m2: float
    uncovered_m2: float
    duration_s: float
    skipped: int
    line_points: tuple[tuple[int, int], ...] = ()
    seafloor_coverage: float | None = None
    fixed_spacing_m: float | None = None
    fixed_seafloor_coverage: float | None = None
    pattern: str = "parallel"
    #: What inside the area is not covered, by cause (:data:`UNCOVERED_CAUSES`), in the model's plane.
    uncovered_parts: tuple[tuple[str, shapely.Geometry], ...] = ()
    #: Joins whose line ends were pulled back so the turn, as sailed, stays in the water; joins where no trim, no
    #: planned turn and none of the nearest pieces did (the nearest is sailed to, and ``check`` names the turn),
    #: or, if more, the places where the whole path, sailed, leaves the water (:func:`places_sailed_out`).
    trimmed_turns: int = 0
    unfit_turns: int = 0
    #: The share of the deep water free of dangers, up to the safety contour (no clearance kept), that is covered:
    #: the band within the clearance of the boundary is never surveyed.
    coverage_to_contour: float | None = None
    #: Per line: its length and the least and greatest charted depth (DRVAL1) of the depth areas it crosses.
    line_depths_m: tuple[tuple[float, float, float], ...] = ()
    swath_angle_deg: float | None = None
    #: Cross lines (tie lines), sailed after the main lines; ``line_points`` marks them too, after the main ones.
    cross_lines: tuple[FloatArray, ...] = ()
    cross_line_m: float = 0.0
    #: Where in ``path_xy`` the transit from the start to the first line ends (its run-in, or its first point),
    #: and that transit's length and time: 0 when the survey was laid without a start.
    entry_index: int = 0
    entry_transit_m: float = 0.0
    entry_transit_s: float = 0.0
    #: With a current: the times over the ground of the heading of fewest lines and of the heading across the
    #: current, and which was kept (:func:`usvmission.planner.plan`).
    current_choice: dict[str, object] | None = None
    #: Turns laid as planned (Dubins) paths at the turn radius, waypoints along their arcs.
    planned_turns: int = 0
    #: Pieces of line shorter than the turn radius (or the spacing, if less), left out.
    short_pieces: int = 0
    #: Lines left out because no turn out of them fits, even with their end pulled back (into a narrow corner).
    dead_end_pieces: int = 0
    #: The perimeter rings sailed (``perimeter``), first, and their length; the coverage counts them.
    perimeter_lines: tuple[FloatArray, ...] = ()
    perimeter_m: float = 0.0

    def from_entry(self) -> Survey:
        """
        The survey entered where its first line is, without the transit from the start it was laid from (its
        lines still ordered from that start): for a planner that routes the way there itself.
        """
        k = self.entry_index
        return replace(self, path_xy=self.path_xy[k:], line_points=tuple((s - k, e - k) for s, e in self.line_points),
                       transit_m=self.transit_m - self.entry_transit_m,
                       duration_s=self.duration_s - self.entry_transit_s, entry_index=0, entry_transit_m=0.0,
                       entry_transit_s=0.0)

    def as_dict(self) -> dict[str, object]:
        """The report's entry."""
        heading: object = CONTOUR if self.pattern == CONTOUR else round(self.heading_deg, 1)
        return {"name": self.name, "heading_deg": heading, "lines": len(self.lines),
                "line_length_m": round(self.line_length_m, 1), "transit_m": round(self.transit_m, 1),
                "coverage": round(self.coverage, 4), "area_m2": round(self.area_m2, 1),
                "navigable_m2": round(self.navigable_m2, 1), "uncovered_m2": round(self.uncovered_m2, 1),
                "duration_s": round(self.duration_s, 1), "unreachable_lines": self.skipped,
                "turns_trimmed": self.trimmed_turns, "turns_planned": self.planned_turns,
                "short_pieces_left_out": self.short_pieces, "dead_end_pieces_left_out": self.dead_end_pieces,
                "turns_leaving_the_water": self.unfit_turns,
                **({} if self.coverage_to_contour is None else
                   {"coverage_to_contour": round(self.coverage_to_contour, 4)}),
                "per_line": [_line_entry(length, lo, hi, self.swath_angle_deg) for length, lo, hi in self.line_depths_m],
                **({"cross_lines": len(self.cross_lines), "cross_line_m": round(self.cross_line_m, 1)}
                   if self.cross_lines else {}),
                **({"current_choice": self.current_choice} if self.current_choice else {}),
                **({"perimeter_lines": len(self.perimeter_lines), "perimeter_m": round(self.perimeter_m, 1)}
                   if self.perimeter_lines else {}),
                "uncovered_by_cause_m2": {cause: round(float(shapely.area(g)), 1) for cause, g in self.uncovered_parts},
                **({} if self.seafloor_coverage is None else {
                    "spacing": "depth-adaptive", "seafloor_coverage": round(self.seafloor_coverage, 4),
                    "fixed_spacing_m": round(self.fixed_spacing_m or 0.0, 1),
                    "fixed_seafloor_coverage": round(self.fixed_seafloor_coverage or 0.0, 4)})}


#: Why part of a survey area is not covered, in the order the parts are taken out.
UNCOVERED_CAUSES = ("outside the charts", "land", "too shallow or no depth charted",
                    "dangers, structures or closed areas", "within the hazard clearance", "navigable, not reached")


def uncovered_parts(model: Model, polygon: shapely.Geometry, seen: shapely.Geometry) -> tuple[tuple[str, shapely.Geometry], ...]:
    """
    The parts of ``polygon`` outside ``seen`` (the covered navigable water), each with its cause
    (:data:`UNCOVERED_CAUSES`); slivers under 1 m2 are dropped.
    """
    area = model.area
    left = shapely.difference(polygon, seen)
    parts = []
    for cause, keep in zip(UNCOVERED_CAUSES, (area.coverage, shapely.difference(area.coverage, area.land), area.deep,
                                               area.free, area.water, None)):
        part = left if keep is None else shapely.difference(left, keep)
        left = shapely.intersection(left, keep) if keep is not None else shapely.Polygon()
        if float(shapely.area(part)) >= 1.0:
            parts.append((cause, part))
    return tuple(parts)


def lay_lines(region: shapely.Geometry, spacing_m: float, heading_deg: float) -> list[FloatArray]:
    """
    The pieces of parallel lines ``spacing_m`` apart, along ``heading_deg`` (true), inside ``region``.

    The lines are centred across the region, so no strip wider than half a spacing is left at either side.
    """
    return [xy for _, xy in lay_rows(region, spacing_m, heading_deg)]


def lay_rows(region: shapely.Geometry, spacing_m: float, heading_deg: float) -> list[tuple[int, FloatArray]]:
    """:func:`lay_lines` with the row (0, 1, ... across the area) of each piece."""
    angle = 90.0 - heading_deg  # degrees true to the plane's angle from +x
    centre = shapely.centroid(region)
    flat = shapely.affinity.rotate(region, -angle, origin=centre)
    w, s, e, n = shapely.bounds(flat)
    count = max(int(math.ceil((n - s) / spacing_m)), 1)
    first = s + ((n - s) - (count - 1) * spacing_m) / 2
    rows = [shapely.LineString([(w - 1.0, first + k * spacing_m), (e + 1.0, first + k * spacing_m)]) for k in range(count)]
    cut = shapely.intersection(np.array(rows, dtype=object), flat)
    return row_pieces(list(cut), angle, centre)


def racetrack(rows: int, skip: int) -> list[int]:
    """
    An order of ``rows`` neighbouring lines in which consecutive lines lie ``skip - 1`` to ``skip + 1`` rows apart
    (a racetrack): blocks of ``2 skip`` rows, each two halves interleaved (0, skip, 1, skip + 1, ...), every other
    block from its second half, so a block ends ``skip + 1`` rows from where the next begins. The last, shorter
    block interleaves its own halves (its steps may be shorter).
    """
    order: list[int] = []
    for b, start in enumerate(range(0, rows, 2 * skip)):
        block = list(range(start, min(start + 2 * skip, rows)))
        half = (len(block) + 1) // 2 if len(block) < 2 * skip else skip
        first, second = block[:half], block[half:]
        if b % 2 and len(second) == len(first):
            first, second = second, first
        for k in range(len(first)):
            order.append(first[k])
            if k < len(second):
                order.append(second[k])
    return order


def best_heading(region: shapely.Geometry, spacing_m: float) -> float:
    """The heading (every 5 degrees) with the fewest pieces of line, then the least length."""
    best: tuple[int, float, float] | None = None
    for heading in range(0, 180, 5):
        lines = lay_lines(region, spacing_m, float(heading))
        score = (len(lines), float(sum(np.hypot(*(xy[1] - xy[0])) for xy in lines)), float(heading))
        if best is None or score[:2] < best[:2]:
            best = score
    return best[2] if best is not None else 0.0


def lay_contour(region: shapely.Geometry, field: DepthField, spacing_m: float, name: str = "survey",
                turn_radius_m: float = 0.0) -> list[FloatArray]:
    """
    Lines along the depth contours inside ``region``: the isobath (a ``DEPARE`` boundary between depths) with the
    most length inside the region, and the curves ``k * spacing_m`` from it on either side (the edges of its
    buffers), each cut to the region. Every point of the region lies within half a spacing of one of those
    curves wherever the way to its nearest contour point stays inside the region.

    A closed curve a boat turning at ``turn_radius_m`` cannot sail round (enclosing less than that circle), or a
    curve shorter than the radius, is left out: what it would cover is the gaps' parallel lines' (issue 32 met
    rings of 0.2 m radius).

    Raises
    ------
    SurveyError
        No depth contour is charted inside the region.
    """
    inner = shapely.buffer(region, -min(1.0, spacing_m / 10))  # the region's own edge is not a contour
    hits = field.tree.query(region, predicate="intersects")
    depth = field.depth_m[hits]
    best: shapely.Geometry | None = None
    for d in np.unique(depth[np.isfinite(depth)])[1:]:  # isobath d: where depths >= d meet shallower ones
        deep = shapely.intersection(shapely.union_all(field.polygons[hits][depth >= d]), region)
        iso = shapely.line_merge(shapely.intersection(shapely.boundary(deep), inner))
        if best is None or shapely.length(iso) > shapely.length(best):
            best = iso
    if best is None or shapely.length(best) < MIN_LINE_M:
        raise SurveyError(f"survey {name!r}: heading_deg = {CONTOUR!r} needs a depth contour inside the area (a "
                          "boundary between DEPARE or DRGARE depths) and none is charted there: give a heading instead")
    contour = shapely.simplify(best, min(1.0, spacing_m / 20))
    out: list[FloatArray] = []
    k = 0
    while k * spacing_m < MAX_CONTOUR_REACH_M:
        ring = contour if k == 0 else shapely.boundary(shapely.buffer(contour, k * spacing_m, quad_segs=16))
        for part in shapely.get_parts(shapely.line_merge(shapely.intersection(ring, region))):
            ring_m2 = (float(shapely.area(shapely.polygons(shapely.get_coordinates(part))))
                       if shapely.get_type_id(part) == 1 and shapely.is_closed(part) else math.inf)
            if shapely.get_type_id(part) == 1 and shapely.length(part) >= max(MIN_LINE_M, turn_radius_m) and \
                    ring_m2 >= math.pi * turn_radius_m ** 2:
                out.append(shapely.get_coordinates(_simplified(part, region, min(CONTOUR_TOLERANCE_M, spacing_m / 40))))
        if shapely.covers(shapely.buffer(contour, (k + 0.5) * spacing_m, quad_segs=16), region):
            break
        k += 1
    return out + _fill_gaps(region, out, spacing_m)


def _fill_gaps(region: shapely.Geometry, lines: list[FloatArray], spacing_m: float) -> list[FloatArray]:
    """
    Parallel lines over what ``lines`` leave more than half a spacing away inside ``region`` (where the way to
    the contour leaves the water, behind a point of land, say), each gap at its own best heading; slivers
    narrower than half a spacing are left.
    """
    if not lines:
        return []
    covered = shapely.union_all(shapely.buffer(np.array([shapely.LineString(ln) for ln in lines], dtype=object),
                                               spacing_m / 2, quad_segs=8))
    gaps = shapely.buffer(shapely.buffer(shapely.difference(region, covered), -spacing_m / 4), spacing_m / 4)
    out: list[FloatArray] = []
    for gap in shapely.get_parts(shapely.intersection(gaps, region)):
        if shapely.get_type_id(gap) in (3, 6) and shapely.area(gap) >= spacing_m ** 2:
            out.extend(lay_lines(gap, spacing_m, best_heading(gap, spacing_m)))
    return out


def _simplified(line: shapely.Geometry, region: shapely.Geometry, tolerance_m: float) -> shapely.Geometry:
    """``line`` with fewer vertices (none moved more than ``tolerance_m``), or as it was where that would leave
    ``region``."""
    fewer = shapely.simplify(line, tolerance_m)
    return fewer if shapely.covers(region, fewer) else line


#: Contour-parallel lines are simplified to within this (m, at most a 40th of the spacing) of the exact curve.
CONTOUR_TOLERANCE_M = 0.5
#: Contour-parallel lines are laid at most this far (m) from their contour.
MAX_CONTOUR_REACH_M = 50_000.0


def plan_survey(model: Model, name: str, polygon_latlon: AreaLatLon, params: SurveyParams,
                start_latlon: tuple[float, float] | None = None,
                progress: Callable[[int, int], None] | None = None) -> Survey:
    """
    Lay and order the lines of one survey area on a model; ``progress(done, total)`` after each piece of line is
    sailed or left.

    ``polygon_latlon`` is one ring of (lat, lon) corners (closed if it is not), or polygons as an area file
    holds them (:func:`~usvmission.mission.formats.area.read_area`: each an outer ring and its holes): every
    part is surveyed and no hole is.

    Raises
    ------
    SurveyError
        A polygon has fewer than 3 points or crosses itself (saying where), the area lies outside the chart, or
        holds no navigable water for this vessel.
    """
    polygon = area_polygon(model, name, polygon_latlon)
    if not shapely.intersects(polygon, model.area.coverage):
        raise SurveyError(f"survey {name!r}: the polygon lies outside the charts' coverage")
    region = shapely.intersection(polygon, model.area.water)
    area_m2 = float(shapely.area(polygon))
    navigable_m2 = float(shapely.area(region))
    field = depth_field(model) if params.swath_angle_deg is not None else None
    if field is not None and not np.isfinite(field.depth_m[field.tree.query(polygon, predicate="intersects")]).any():
        raise SurveyError(f"survey {name!r}: swath_angle_deg needs charted depths, and the chart has no depth "
                          "area (DEPARE or DRGARE with DRVAL1) in the area")
    if navigable_m2 <= 0:
        raise SurveyError(f"survey {name!r}: no water inside the polygon is navigable for this vessel (land, too "
                          f"shallow for {model.vessel.required_depth_m:g} m, or within the {model.vessel.hazard_clearance_m:g} "
                          "m clearance)")
    adaptive = None
    if field is not None:
        hits = field.tree.query(region, predicate="intersects")
        depths = field.depth_m[hits][np.isfinite(field.depth_m[hits])]
        weights = shapely.area(shapely.intersection(field.polygons[hits], region))[np.isfinite(field.depth_m[hits])]
        typical = float(depths[np.argsort(depths)][np.searchsorted(np.cumsum(weights[np.argsort(depths)]),
                                                                   weights.sum() / 2)])  # the area's median depth
        spacing = max(swath_m(typical, params.swath_angle_deg) * (1 - params.overlap), 1.0)  # type: ignore[arg-type]
        adaptive = (field, spacing)
    else:
        spacing = params.line_spacing_m
    contour = params.heading_deg == CONTOUR
    # the lines end a little inside the water's edge, never on it: a boat holding at the last one drifts
    laying = shapely.buffer(region, -LINE_INSET_M)
    if shapely.is_empty(laying):
        laying = region
    heading = math.nan if contour else (best_heading(region, spacing) if params.heading_deg is None
                                        else float(params.heading_deg) % 180.0)
    if contour:  # along the depth contours, spaced by the swath at the area's median depth where adaptive
        pieces = lay_contour(region, adaptive[0] if adaptive is not None else depth_field(model), spacing, name,
                             model.vessel.min_turn_radius_m)
    elif adaptive is not None:
        pieces = lay_adaptive(laying, adaptive[0], heading, params.swath_angle_deg, params.overlap)  # type: ignore[arg-type]
    else:
        pieces = lay_lines(laying, spacing, heading)
    order: list[int] | None = None
    rmin = model.vessel.min_turn_radius_m
    short = 0
    if not contour:  # a piece shorter than a turn (between reefs, say) costs two turns for a few metres of line
        keep = [p for p in pieces if _length(p) >= min(rmin, spacing)]
        if keep:
            short, pieces = len(pieces) - len(keep), keep
    if not contour and adaptive is None and 0 < spacing < 2 * rmin:  # a turn to the next line would be a hairpin
        rows = lay_rows(laying, spacing, heading)
        if len({k for k, _ in rows}) == len(rows) and len(rows) > 2:  # one piece a row: a racetrack fits
            order = racetrack(len(rows), int(math.ceil(2 * rmin / spacing)) + 1)  # steps >= (skip - 1) spacing >= 2 r
    if start_latlon is not None:
        here = anchor_point(model, "start", *start_latlon).xy  # a start off the water is refused, saying why
    n_main = len(pieces)
    if params.cross_spacing_m > 0 and not contour:  # tie lines square to the main ones, sailed after them
        pieces = [*pieces, *lay_lines(laying, params.cross_spacing_m, (heading + 90.0) % 180.0)]
    n_cross = len(pieces)
    if params.perimeter:  # the edge of the water first
        pieces = [*pieces, *perimeter_rings(region, rmin, spacing)]
    if start_latlon is None:  # begun where the first piece sailed begins (a ring, if any, is sailed first)
        here = pieces[n_cross if len(pieces) > n_cross else order[0] if order is not None else 0][0]
    routes: dict[bytes, FloatArray | None] = {}  # the router's ways found in this survey, by their ends
    left_out: set[int] = set()  # pieces whose way out, sailed whole, grounded in an earlier attempt
    v = model.vessel
    sail = SailParams(v.cruise_speed_mps, v.min_turn_radius_m, v.arrived_radius_m)
    water = model.area.water
    shapely.prepare(water)
    fitting = not contour and adaptive is None  # straight parallel lines; the others' turns are judged by `check`
    joins: dict[tuple[object, ...], Join | None] = {}  # the joins tried, by what they were tried from and into

    def joined(prev: FloatArray | None, here: FloatArray, piece: FloatArray, loops: bool,
               lead_up: FloatArray | None) -> Join | None:
        """:func:`join_piece`, each asked once: a survey laid again (``left_out``) asks the same until it parts
        from the last attempt."""
        key = tuple(None if a is None else a.tobytes() for a in (prev, here, piece, lead_up)) + (loops,)
        if key not in joins:
            joins[key] = join_piece(model, prev, here, piece, sail, params.lead_in_m, loops, lead_up, routes)
        return joins[key]

    start_xy = here
    for attempt in range(MAX_REPLANS + 1):
        here = start_xy
        kinds: list[str] = []  # per line laid: "main", "cross" or "perimeter"
        todo = [k for k in range(len(pieces)) if k not in left_out]
        sailed_k: list[int] = []  # per line laid, its piece
        path: list[FloatArray] = [here]
        lines: list[FloatArray] = []
        line_m = transit_m = 0.0
        skipped = 0
        turns = 0
        trimmed = unfit = laid = 0
        ran_out = False
        marks: list[tuple[int, int]] = []
        entry_index, entry_m = 0, 0.0
        total = len(pieces)
        # the states before the last lines were laid, to leave them out again, latest last
        befores: deque[tuple[Any, ...]] = deque(maxlen=MAX_LEFT_OUT)
        dead_ends = 0
        while todo:
            if progress is not None:
                progress(total - len(todo), total)
            main_left = [k for k in todo if k < n_main]
            rims_left = [k for k in todo if k >= n_cross]
            if rims_left:
                candidates = rims_left
            elif main_left:
                candidates = [order[len(order) - len(main_left)]] if order is not None else main_left
            else:
                candidates = todo
            ends = sorted((float(np.hypot(*(pieces[k][e] - here))), k, e) for k in candidates
                          for e in (range(len(pieces[k]) - 1) if k >= n_cross else (0, -1)))
            prev = (np.array(path[-2:]) if ran_out else lines[-1]) if lines else None
            # the path sailed before prev (path ends with prev), to where the boat settles on it
            lead_up = np.array(path[max(0, len(path) - len(prev) - LEAD_UP_POINTS):len(path) - len(prev) + 1]) \
                if prev is not None and len(path) > len(prev) else None
            join: Join | None = None
            unfit_tried: list[tuple[Join, int]] = []  # the reachable pieces no turn fits, nearest first
            # the nearest pieces by the shortest turns; where none fits, by the Dubins loops too
            for loops in (False, True) if fitting and lines else (False,):
                for _, k, e in (ends[:JOIN_ENDS] if fitting and lines else ends[:1]):
                    if k not in todo:  # its other end was tried
                        continue
                    piece = _oriented(pieces[k], e, closed=k >= n_cross)
                    tried = joined(prev if fitting else None, here, piece, loops, lead_up)
                    if tried is None:  # no way there from here
                        todo.remove(k)
                        skipped += 1
                    elif tried.fits:
                        join = tried
                        break
                    else:
                        unfit_tried.append((tried, k))
                if join is not None or not unfit_tried:
                    break
            # where no turn fits: the nearest piece whose join, sailed, keeps to the free water (only the clearance
            # cut), else the nearest, which grounds
            fallback = unfit_tried[0] if join is None and unfit_tried else None
            grounds = fallback is not None and fitting and prev is not None
            if grounds:
                assert prev is not None
                for tried, k in unfit_tried:
                    if not _grounds(model, prev, tried, sail, lead_up):
                        fallback, grounds = (tried, k), False
                        break
            if grounds and not ran_out:
                # a line into a corner too narrow to turn in: its end pulled back farther, to where a turn fits
                assert prev is not None
                for f in DEAD_END_STEPS:
                    cut = f * max(rmin, 1.0)
                    if cut >= _length(prev) - 1.0:
                        break
                    shorter = _trim(prev, cut, end=True)
                    for _, k, e in ends[:JOIN_ENDS]:
                        if k in todo:
                            piece = _oriented(pieces[k], e, closed=k >= n_cross)
                            tried = joined(shorter, shorter[-1], piece, True, lead_up)
                            if tried is not None and tried.fits:
                                join = replace(tried, cut_end=tried.cut_end + cut)
                                break
                    if join is not None:
                        break
            if join is None and grounds and befores:
                # nor that: the line is left out (a short one in a corner, say) and the way on sought from the one
                # before; where that grounds too, it is left out as well (a corner line whose way out was found to
                # ground only after the line laid from it was left out)
                before = befores.pop()
                path, lines, marks, kinds = list(before[0]), list(before[1]), list(before[2]), list(before[3])
                here, ran_out, transit_m, trimmed, laid, turns, entry_index, entry_m, sailed_k = before[4:]
                sailed_k = list(sailed_k)
                dead_ends += 1
                continue
            if join is None and fallback is not None:  # no turn into the nearest pieces fits: the nearest, said
                join, k = fallback
                unfit += 1
            if join is None:
                continue
            todo.remove(k)
            befores.append((list(path), list(lines), list(marks), list(kinds), here, ran_out, transit_m, trimmed, laid,
                            turns, entry_index, entry_m, list(sailed_k)))
            piece, leg, lead = join.piece, join.leg, join.lead
            if join.cut_end > 0 or join.cut_start > 0:
                trimmed += 1
                if ran_out:  # after a run-out the boat turns at its end: shorten that, not the line
                    path[-1] = leg[0]
                else:
                    lines[-1] = _trim(prev, join.cut_end, end=True)  # type: ignore[arg-type]
                    path[len(path) - (len(prev) - 1):] = list(lines[-1][1:])  # type: ignore[arg-type]
                    marks[-1] = (marks[-1][0], len(path) - 1)
            laid += join.planned
            b = piece[-1]
            transit_m += float(np.hypot(*np.diff(leg, axis=0).T).sum()) if len(leg) > 1 else 0.0
            path.extend(leg[1:])
            if not lines and start_latlon is not None:  # the way from the start ends here (at the run-in, if one)
                entry_index = len(path) - 1 - (1 if lead is not None else 0)
                entry_m = float(np.hypot(*np.diff(np.array(path[:entry_index + 1]), axis=0).T).sum())
            path.extend(piece[1:])
            marks.append((len(path) - len(piece), len(path) - 1))
            lines.append(np.array(piece))
            kinds.append("main" if k < n_main else "cross" if k < n_cross else "perimeter")
            sailed_k.append(k)
            turns += 1
            here = b
            out_point = _lead_in(model, b, piece[-2], params.run_out_m)  # the run-in's rule, past the line's end
            ran_out = out_point is not None
            if out_point is not None:
                path.append(out_point)
                transit_m += params.run_out_m
                here = out_point
        if not fitting or not lines or model.exact is None or attempt == MAX_REPLANS:
            break
        # the whole path sailed: where it leaves the free water (a turn judged alone, after a short line, can), the
        # line before each place is left out and the survey laid again
        grounded = places_sailed_out(np.array(path), sail, model.exact.free)
        if not grounded:
            break
        for place in grounded:
            j = max([i for i, (a, _) in enumerate(marks) if a <= place[0]], default=0)
            left_out.add(sailed_k[j])
    dead_ends += len(left_out)
    if not lines:
        raise SurveyError(f"survey {name!r}: no line of the area can be reached from the start")
    if fitting:  # the whole path sailed: a turn judged alone can still leave the water after a short line
        unfit = max(unfit, len(places_sailed_out(np.array(path), sail, water)))
    lengths = [float(np.hypot(*np.diff(ln, axis=0).T).sum()) for ln in lines]
    line_m = sum(x for x, c in zip(lengths, kinds) if c == "main")
    cross_m = sum(x for x, c in zip(lengths, kinds) if c == "cross")
    rim_m = sum(x for x, c in zip(lengths, kinds) if c == "perimeter")
    cross_lines = tuple(ln for ln, c in zip(lines, kinds) if c == "cross")
    rims = tuple(ln for ln, c in zip(lines, kinds) if c == "perimeter")
    lines = [ln for ln, c in zip(lines, kinds) if c == "main"]  # the main lines and the rims: what is covered
    covered = shapely.union_all(shapely.buffer(np.array([shapely.LineString(ln) for ln in (*lines, *rims)],
                                                        dtype=object), spacing / 2, quad_segs=8))
    inside = float(shapely.area(shapely.intersection(covered, region)))
    v = model.vessel
    turn_s = math.pi * max(v.min_turn_radius_m, spacing / 2) / v.cruise_speed_mps
    duration = (line_m + cross_m + rim_m + transit_m) / v.cruise_speed_mps + max(turns - 1 - laid, 0) * turn_s
    seafloor = fixed_seafloor = None
    coverage = inside / navigable_m2
    seen = shapely.intersection(covered, region)
    if adaptive is not None:
        angle = float(params.swath_angle_deg)  # type: ignore[arg-type]
        seen = shapely.intersection(swath_cover(lines, adaptive[0], angle), region)
        seafloor = float(shapely.area(seen)) / navigable_m2
        fixed = lay_lines(region, spacing, best_heading(region, spacing) if contour else heading)
        fixed_seafloor = seafloor_coverage(fixed, region, adaptive[0], angle)
        coverage = seafloor
        inside = seafloor * navigable_m2
    return Survey(name, heading, tuple(lines), np.array(path), line_m, transit_m, coverage, area_m2,
                  navigable_m2, navigable_m2 - inside, duration, skipped, tuple(marks), seafloor,
                  spacing if adaptive is not None else None, fixed_seafloor, CONTOUR if contour else "parallel",
                  uncovered_parts(model, polygon, seen), trimmed, unfit, _to_contour(model, polygon, seen),
                  tuple(line_depths(model, ln) for ln in lines), params.swath_angle_deg, cross_lines, cross_m,
                  entry_index, entry_m, entry_m / v.cruise_speed_mps, planned_turns=laid, perimeter_lines=rims, short_pieces=short, dead_end_pieces=dead_ends,
                  perimeter_m=rim_m)


def line_depths(model: Model, line: FloatArray) -> tuple[float, float, float]:
    """A line's length and the least and greatest charted depth (DRVAL1) of the depth areas it crosses (NaN none)."""
    length = float(np.hypot(*np.diff(line, axis=0).T).sum())
    ll = model.frame.geometry_to_lonlat(shapely.LineString(line))
    found = []
    for name in ("DEPARE", "DRGARE"):
        layer = model.chart.layer(name)
        if len(layer):
            hit = shapely.intersects(layer.geometries, ll)
            found.append(layer.attribute("DRVAL1")[hit])
    depths = np.concatenate(found) if found else np.empty(0)
    depths = depths[np.isfinite(depths)]
    return (length, float(depths.min()), float(depths.max())) if depths.size else (length, math.nan, math.nan)


def _line_entry(length_m: float, least_m: float, most_m: float, swath_angle_deg: float | None) -> dict[str, object]:
    """A line's report entry: its length, charted depth range and, with a swath angle, the swath at that depth."""
    entry: dict[str, object] = {"length_m": round(length_m, 1),
                                "depth_m": None if math.isnan(least_m) else [round(least_m, 1), round(most_m, 1)]}
    if swath_angle_deg is not None and not math.isnan(least_m):
        entry["swath_m"] = [round(swath_m(max(least_m, 0.0), swath_angle_deg), 1),
                            round(swath_m(max(most_m, 0.0), swath_angle_deg), 1)]
    return entry


def _to_contour(model: Model, polygon: shapely.Geometry, seen: shapely.Geometry) -> float | None:
    """Of the area's deep water free of dangers (before the clearance), the share ``seen`` covers."""
    free = shapely.intersection(polygon, model.area.free)
    total = float(shapely.area(free))
    return float(shapely.area(shapely.intersection(seen, free))) / total if total > 0 else None


#: A survey area: one ring of (lat, lon) corners, or polygons, each an outer ring and its holes.
AreaLatLon = Sequence[tuple[float, float]] | Sequence[Sequence[Sequence[tuple[float, float]]]]


def area_parts(area: AreaLatLon) -> list[list[list[tuple[float, float]]]]:
    """The polygons of an area (each its rings, the outer first), every ring closed."""
    nested: Any = area
    parts: Any = [[list(nested)]] if nested and isinstance(nested[0][0], (int, float)) else \
        [[list(r) for r in rings] for rings in nested]  # one ring of corners, or polygons of rings
    out = []
    for rings in parts:
        closed_rings = [[(float(a), float(b)) for a, b in r] for r in rings]
        out.append([r if not r or r[0] == r[-1] else [*r, r[0]] for r in closed_rings])
    return out


def area_polygon(model: Model, name: str, area: AreaLatLon) -> shapely.Geometry:
    """
    The area in the model's plane: the union of its polygons less their holes.

    Raises
    ------
    SurveyError
        A ring has fewer than 3 distinct points, or a polygon is not a simple area (where, in lat/lon).
    """
    polys = []
    for k, rings in enumerate(area_parts(area)):
        part = f" (part {k + 1})" if k else ""
        xy_rings = []
        for ring in rings:
            if len({tuple(p) for p in ring}) < 3:
                raise SurveyError(f"survey {name!r}{part}: a polygon needs at least 3 distinct points, got "
                                  f"{len({tuple(p) for p in ring})}")
            x, y = model.frame.to_xy(np.array([p[1] for p in ring]), np.array([p[0] for p in ring]))
            xy_rings.append(np.column_stack([x, y]))
        poly = shapely.Polygon(xy_rings[0], xy_rings[1:])
        if not shapely.is_valid(poly):
            raise SurveyError(f"survey {name!r}{part}: the polygon is not a simple area "
                              f"({_reason_latlon(model, shapely.is_valid_reason(poly))})")
        polys.append(poly)
    return polys[0] if len(polys) == 1 else shapely.union_all(polys)


def _reason_latlon(model: Model, why: str) -> str:
    """GEOS's reason with its position in lat/lon rather than the model's metres ("Self-intersection at ...")."""
    import re

    m = re.match(r"(.*?)\[(-?[\d.eE+-]+) (-?[\d.eE+-]+)\]", why)
    if not m:
        return why
    lon, lat = model.frame.to_lonlat(float(m.group(2)), float(m.group(3)))
    return f"{m.group(1).lower()} at {float(lat):.6f}, {float(lon):.6f}"


#: Line ends are pulled back from a turn that leaves the water in these steps, times the turn radius.
TRIM_STEPS = (0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0)
#: Where no turn out of a line fits at those and the nearest, sailed, would leave the free water (not only the
#: clearance), its end alone is pulled back farther, in these steps (a line run into a corner narrower than a
#: turn); where none fits either, the line is left out.
DEAD_END_STEPS = (4.0, 6.0, 8.0, 12.0, 16.0)

#: A planned turn's waypoints lie this much of its arcs apart (30 degrees: the chord is 3.4 % of the radius inside
#: the arc).
TURN_STEP_RAD = math.pi / 6
#: The sharpest bend a straight join may make: at a near reversal the way the boat turns (left or right) hangs on
#: centimetres of where it is, so a straight hairpin judged clear alone grounded, sailed whole (Tacoma's waterways:
#: 31 m out at a 170-degree bend); beyond this only a planned turn, whose arc says the way round, is laid.
MAX_STRAIGHT_BEND_DEG = 150.0
#: How many points of the path before a line are sailed with it, at most, where it is too short to settle on.
LEAD_UP_POINTS = 40


#: At most this many lines in a row are left out, the last first, where the way on from each grounds (see
#: ``DEAD_END_STEPS``).
MAX_LEFT_OUT = 3

#: How many times a survey is laid again, each time without the lines after which its whole path, sailed,
#: left the free water.
MAX_REPLANS = 3

#: Piece ends tried, nearest first, for a join that fits (both ends of a piece count), before the nearest is
#: joined by one that does not.
JOIN_ENDS = 8


@dataclass(frozen=True)
class Join:
    """
    The way from a line's end into the next piece (:func:`join_piece`).

    Attributes
    ----------
    piece
        The piece, its start pulled back by ``cut_start``.
    leg
        The way from the (pulled back) end of the last line to the piece's first point, its run-in included.
    lead
        The run-in's first point, if one.
    cut_end, cut_start
        Metres pulled back from the last line's end and the piece's start.
    planned
        Whether the turn is a planned (Dubins) one laid as waypoints.
    fits
        Whether the way, sailed, stays in the navigable water.
    """

    piece: FloatArray
    leg: FloatArray
    lead: FloatArray | None
    cut_end: float = 0.0
    cut_start: float = 0.0
    planned: bool = False
    fits: bool = True


def join_piece(model: Model, prev: FloatArray | None, here: FloatArray, piece: FloatArray, sail: SailParams,
               lead_m: float = 0.0, loops: bool = False, lead_up: FloatArray | None = None,
               routes: dict[bytes, FloatArray | None] | None = None) -> Join | None:
    """
    The way from ``here`` into ``piece``; with ``prev``, the line (or run-out) just sailed, ending at ``here``, its
    turn fitted as the boat sails it (:func:`_fit_turn`): planned, straight, or the router's way with its turns
    judged as sailed; with ``loops``, Dubins loops where no shortest turn fits; ``lead_up``, the path sailed
    before ``prev`` (ending at its first point), is sailed too where ``prev`` is shorter than the way the boat
    needs to settle on it; ``routes`` keeps the router's ways already found (one survey asks for the same way
    again and again: 629 routes, 345 of them different, on Tacoma's waterways). None where the piece cannot be
    reached.
    """
    water = model.area.water
    fit = _fit_turn(model, prev, piece, sail, water, lead_m, loops, lead_up) if prev is not None else (0.0, 0.0, None)
    cut_end, cut_start, turn = fit if fit is not None else (0.0, 0.0, None)
    end = _trim(prev, cut_end, end=True)[-1] if prev is not None and cut_end > 0 else here
    piece = _trim(piece, cut_start, end=False)
    a = piece[0]
    lead = _lead_in(model, a, piece[1], lead_m)
    target = lead if lead is not None else a
    leg = np.vstack([end[None, :], turn, target[None, :]]) if turn is not None else \
        _transit(model, end, target, routes)
    if leg is None:
        return None
    if lead is not None:  # run in along the line's own direction before it starts
        leg = np.vstack([leg, a[None, :]])
    fits = fit is not None
    if prev is not None and fits and turn is None and len(leg) > 2:  # a routed join: its turns as sailed
        fits = sails_in(np.vstack([_settling(_trim(prev, cut_end, end=True), lead_up, sail), leg[1:-1],
                                    _head(piece, sail)]), sail, water)
        if not fits:  # the route from ends pulled back, where the turns into and out of it have room
            for t in (f * max(sail.turn_radius_m, 1.0) for f in TRIM_STEPS):
                cuts = (min(t, max(_length(prev) - 1.0, 0.0)), min(t, max(_length(piece) - 1.0, 0.0)))
                before, after = _trim(prev, cuts[0], end=True), _trim(piece, cuts[1], end=False)
                lead = _lead_in(model, after[0], after[1], lead_m)
                routed = _transit(model, before[-1], lead if lead is not None else after[0], routes)
                if routed is None:
                    continue
                routed = routed if lead is None else np.vstack([routed, after[:1]])
                if sails_in(np.vstack([_settling(before, lead_up, sail), routed[1:-1], _head(after, sail)]), sail, water):
                    return Join(after, routed, lead, cuts[0], cuts[1], False, True)
    return Join(piece, leg, lead, cut_end, cut_start, turn is not None, fits)


def perimeter_rings(region: shapely.Geometry, turn_radius_m: float, spacing_m: float) -> list[FloatArray]:
    """
    The rings a boat sails round the edge of ``region`` (the navigable water, its clearance kept), as a field's
    headland passes: every boundary, outer and islands', moved half a spacing inside (the first ring's swath
    reaches the edge), then one spacing farther for each next ring, as many as cover two turn radii from the edge
    (:func:`perimeter_count`: the band a turn between neighbouring lines reaches beyond their ends, which the
    lines leave). Each is opened by the turn radius, so it rounds a corner of water at that radius; round a
    corner of land it may bend tighter, where the boat's wider turn takes it off the land, not onto it.
    Simplified to half a metre; rings shorter than a turn circle are left out.
    """
    r = max(turn_radius_m, 1.0)
    rings: list[FloatArray] = []
    for k in range(perimeter_count(turn_radius_m, spacing_m)):
        inset = spacing_m / 2 + k * spacing_m
        inner = shapely.buffer(shapely.buffer(region, -(inset + r), quad_segs=8), r, quad_segs=8)
        for poly in shapely.get_parts(inner):
            for ring in (shapely.get_exterior_ring(poly),
                         *shapely.get_interior_ring(poly, np.arange(shapely.get_num_interior_rings(poly)))):
                xy = shapely.get_coordinates(shapely.simplify(ring, 0.5))
                if len(xy) >= 4 and float(shapely.length(ring)) >= 2 * math.pi * r:
                    rings.append(xy)
    return rings


def perimeter_count(turn_radius_m: float, spacing_m: float) -> int:
    """How many perimeter rings :func:`perimeter_rings` lays: enough to cover two turn radii from the edge (the
    reach of a turn between lines a spacing apart, beyond their ends: 46 m at 20 m spacing and a 20 m radius),
    at least one. Measured on the four bench areas at 20 m: one ring (then laid a turn radius in) covered
    90.8-98.1 % of the navigable water, two 97.2-99.7 %, three 97.7-99.9 % for 7 % more path."""
    return max(1, round(2 * max(turn_radius_m, 1.0) / spacing_m))


def _oriented(piece: FloatArray, e: int, closed: bool) -> FloatArray:
    """A piece sailed from its end ``e``: a line from its first (0) or last (-1) point, a closed ring from its
    vertex ``e`` round to it."""
    if closed:
        return np.vstack([piece[e:-1], piece[:e + 1]])
    return piece if e == 0 else piece[::-1]


def _length(line: FloatArray) -> float:
    return float(np.hypot(*np.diff(line, axis=0).T).sum())


def _fit_turn(model: Model, last: FloatArray, piece: FloatArray, sail: SailParams, water: shapely.Geometry,
              lead_m: float = 0.0, loops: bool = False,
              lead_up: FloatArray | None = None) -> tuple[float, float, FloatArray | None] | None:
    """
    The turn from line ``last`` into ``piece`` as it will be sailed: how far to pull back the end of ``last`` and
    the start of ``piece`` (metres each), and the join's waypoints between them.

    At each pull-back, least first (none, then :data:`TRIM_STEPS` turn radii, the line's end, the next one's start
    or both), the turn is tried as the shortest Dubins path at the vessel's turn radius
    (:mod:`usvmission.routing.dubins`, laid as waypoints every :data:`TURN_STEP_RAD` of arc), then as one straight
    join; with ``loops``, where none fits at any pull-back, the other Dubins words (the loops the other way round)
    at each. The first
    whose track, sailed turning from the arrived radius and from the waypoint
    (:func:`~usvmission.routing.sailed.sailed_path`), stays in the navigable water is kept. The join is None for the straight join (the planner lays it), an empty array
    where the Dubins path is straight. None where nothing fits: the join is left as it is.
    """
    exact = model.exact
    straight_ok = exact is None or exact.leg_ok(last[-1], piece[0])
    len_last = float(np.hypot(*np.diff(last, axis=0).T).sum())
    len_next = float(np.hypot(*np.diff(piece, axis=0).T).sum())
    r = sail.turn_radius_m
    for other_words in (False, True) if loops else (False,):  # the shortest turns at every pull-back, then loops
        tried: set[tuple[float, float]] = set()
        for t in (0.0, *(f * max(r, 1.0) for f in TRIM_STEPS)):
            for u, w in ((t, 0.0), (0.0, t), (t, t)):  # the line's end, the next one's start, or both, least first
                cut = (min(u, max(len_last - 1.0, 0.0)), min(w, max(len_next - 1.0, 0.0)))
                if cut in tried:
                    continue
                tried.add(cut)
                before, after = _trim(last, cut[0], end=True), _trim(piece, cut[1], end=False)
                lead = _lead_in(model, after[0], after[1], lead_m)
                into = after if lead is None else np.vstack([lead[None, :], after])
                words = dubins_paths(pose_at_end(before), pose_at_start(into), r) if r > 0 else []
                for word in words[1:] if other_words else words[:1]:
                    turn = word.points(TURN_STEP_RAD)[1:-1]
                    legs = np.vstack([before[-1:], turn, into[:1]])
                    if (exact is None or all(exact.leg_ok(p, q) for p, q in zip(legs[:-1], legs[1:]))) and \
                            sails_in(np.vstack([_settling(before, lead_up, sail), turn, _head(into, sail)]), sail, water):
                        return cut[0], cut[1], turn
                if not other_words and _bend_deg(before[-2], before[-1], into[0]) <= MAX_STRAIGHT_BEND_DEG and \
                        (exact is None or exact.leg_ok(before[-1], into[0])) and \
                        sails_in(np.vstack([_settling(before, lead_up, sail), _head(into, sail)]), sail, water):
                    return cut[0], cut[1], None
    return (0.0, 0.0, None) if not straight_ok else None  # routed round something: the route's turns are judged


def _bend_deg(a: FloatArray, b: FloatArray, c: FloatArray) -> float:
    """How far the way a -> b -> c turns at b, in degrees (0 straight on, 180 straight back)."""
    u, w = b - a, c - b
    nu, nw = float(np.hypot(*u)), float(np.hypot(*w))
    if nu == 0 or nw == 0:
        return 0.0
    return math.degrees(math.acos(max(-1.0, min(1.0, float(u @ w) / (nu * nw)))))


def _grounds(model: Model, prev: FloatArray, join: Join, sail: SailParams, lead_up: FloatArray | None = None) -> bool:
    """Whether ``join`` out of the line ``prev``, sailed, leaves the free water (land, too shallow, a danger, a
    structure or a closed area: what ``check`` calls an alarm), not only the clearance kept from it."""
    exact = model.exact
    if exact is None:
        return False
    before = _trim(prev, join.cut_end, end=True)
    return not sails_in(np.vstack([_settling(before, lead_up, sail), join.leg[1:-1], _head(join.piece, sail)]), sail,
                         exact.free)


def places_sailed_out(path: FloatArray, sail: SailParams, water: shapely.Geometry,
                      tolerance_m: float = 1.0) -> list[list[int]]:
    """
    The places where the waypoints ``path``, sailed whole (turning from the arrived radius and from each
    waypoint, as :func:`sails_in` and ``check`` judge them), leave ``water`` by more than ``tolerance_m`` (a
    metre: ``check`` judges against its own polygons of the same chart, which differ from the model's by tenths
    of a metre): per place, the legs (numbered from 1) whose track leaves it, legs within three of each other
    counted as one place.
    """
    legs_out: set[int] = set()
    for r in (sail.arrived_radius_m, 0.5):
        track, legs = sailed_path(path, replace(sail, arrived_radius_m=r))
        out = ~shapely.contains_xy(water, *track.T)
        if out.any():
            out[out] = ~shapely.dwithin(water, shapely.points(track[out]), tolerance_m)
        legs_out.update(int(leg) for leg in legs[out])
    places: list[list[int]] = []
    for leg in sorted(legs_out):
        if places and leg - places[-1][-1] <= 3:
            places[-1].append(leg)
        else:
            places.append([leg])
    return places


def _tail(line: FloatArray, sail: SailParams) -> FloatArray:
    """The last points of ``line`` spanning at least the way a boat needs to settle on it (three turn radii and
    the arrived radius), so a turn out of a curved line (a perimeter ring) is sailed from where the boat is."""
    reach = 3 * sail.turn_radius_m + sail.arrived_radius_m
    back = np.cumsum(np.hypot(*np.diff(line[::-1], axis=0).T))
    k = int(np.searchsorted(back, reach)) + 2
    return line[-min(max(k, 2), len(line)):]


def _settling(line: FloatArray, lead_up: FloatArray | None, sail: SailParams) -> FloatArray:
    """
    The way the boat comes to the end of ``line``: its last points spanning the way it needs to settle
    (:func:`_tail`), the path before it (``lead_up``, ending at the line's first point) included where the line
    is shorter: a line cut to a metre by a pull-back, judged alone, was sailed as if the boat came along it, while
    it came out of a turn (Burnett Inlet: 28 m out of the water, sailed whole).
    """
    whole = line if lead_up is None or len(lead_up) < 2 else np.vstack([lead_up[:-1], line])
    return _tail(whole, sail)


def _head(line: FloatArray, sail: SailParams) -> FloatArray:
    """The first points of ``line`` spanning at least that way (:func:`_tail`)."""
    return _tail(line[::-1], sail)[::-1]


def sails_in(corner: FloatArray, sail: SailParams, water: shapely.Geometry) -> bool:
    """Whether the waypoints ``corner``, sailed turning from the arrived radius and from each waypoint, keep to
    ``water``, both ways round wherever they turn straight back (:func:`_either_way`)."""
    return all(_in_water(water, sailed_path(c, replace(sail, arrived_radius_m=r))[0])
               for c in _either_way(corner) for r in (sail.arrived_radius_m, 0.5))


#: How far the way on from a near reversal is moved to either side to judge both ways round (:func:`_either_way`).
REVERSAL_SHIFT_M = 1.0


def _either_way(corner: FloatArray) -> list[FloatArray]:
    """
    ``corner``, and, at each waypoint where it turns back by more than :data:`MAX_STRAIGHT_BEND_DEG`, the same
    with the way on from there moved :data:`REVERSAL_SHIFT_M` to either side: at a reversal onto (nearly) the same
    line the boat turns left or right on centimetres of where it is, so both ways round must keep to the water
    (a join in Tacoma's waterways, judged alone, turned the side that fits; sailed whole, the other, 31 m out).
    """
    variants = [corner]
    for i in range(1, len(corner) - 1):
        if _bend_deg(corner[i - 1], corner[i], corner[i + 1]) > MAX_STRAIGHT_BEND_DEG:
            u = corner[i] - corner[i - 1]
            normal = np.array([-u[1], u[0]]) / float(np.hypot(*u))
            for side in (-1.0, 1.0):
                moved = corner.copy()
                moved[i + 1:] += side * REVERSAL_SHIFT_M * normal
                variants.append(moved)
    return variants


def _in_water(water: shapely.Geometry, track: FloatArray, tolerance_m: float = 0.5) -> bool:
    """Whether every point of ``track`` lies in ``water`` (on its edge, within ``tolerance_m``, counts: the lines
    are clipped to it)."""
    out = ~shapely.contains_xy(water, *track.T)
    return not out.any() or bool(shapely.dwithin(water, shapely.points(track[out]), tolerance_m).all())


def _trim(line: FloatArray, cut_m: float, end: bool) -> FloatArray:
    """``line`` shortened by ``cut_m`` metres at its end (or its start)."""
    if cut_m <= 0:
        return line
    ls = shapely.LineString(line if end else line[::-1])
    keep = shapely.get_coordinates(shapely.ops.substring(ls, 0.0, max(float(ls.length) - cut_m, 0.0)))
    out: FloatArray = keep if end else keep[::-1]
    return out


def _lead_in(model: Model, a: FloatArray, b: FloatArray, lead_m: float) -> FloatArray | None:
    """The point ``lead_m`` before ``a`` on the line b -> a produced, if the straight run-in keeps the clearance."""
    exact = model.exact
    length = float(np.hypot(*(b - a)))
    if lead_m <= 0 or exact is None or length == 0:
        return None
    p: FloatArray = a - (b - a) / length * lead_m
    return p if exact.point_ok(p) and exact.leg_ok(p, a) else None


def _transit(model: Model, p: FloatArray, q: FloatArray,
             routes: dict[bytes, FloatArray | None] | None = None) -> FloatArray | None:
    """The way from p to q: straight where the chart's geometry clears it, else the router's route (kept in, and
    taken from, ``routes``)."""
    if np.allclose(p, q):
        return np.array([p])
    exact = model.exact
    if exact is not None and exact.leg_ok(p, q):
        return np.array([p, q])
    key = np.asarray(p, dtype=float).tobytes() + np.asarray(q, dtype=float).tobytes()
    if routes is not None and key in routes:
        found = routes[key]
        return None if found is None else found.copy()
    lon, lat = model.frame.to_lonlat(np.array([p[0], q[0]]), np.array([p[1], q[1]]))
    xy: FloatArray | None
    try:
        s = anchor_point(model, "transit start", float(lat[0]), float(lon[0]))
        g = anchor_point(model, "transit goal", float(lat[1]), float(lon[1]))
        xy = route_between(model, s, g, turns=False).xy  # its turns are judged as sailed here
    except (NoPathError, PlanningError):
        xy = None
    if routes is not None:
        routes[key] = None if xy is None else xy.copy()
    return xy
