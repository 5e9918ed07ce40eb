"""
Survey areas (issue 23): our lines over the navigable water beside a plain boustrophedon over the polygon, on
the same real polygons and the same line spacing (20 m), draft 2 m, clearance 20 m.

The plain pattern is what QGroundControl's Survey and Mission Planner's Survey (Grid) lay: parallel lines
across the whole polygon, at our chosen heading, knowing nothing of the water. For each: metres of line over
land, water too shallow for the draft, or within 1 m of a charted danger or structure (the free water with no
clearance at all); metres within the 20 m clearance; the share of the navigable water within half a spacing
of a line (for the plain pattern counting only its line that lies in navigable water, the rest not being
sailable); planning time per area (a fresh model each, charts read once).

``--peer fields2cover`` (issue 32) compares the surveys with Fields2Cover's on the same areas instead: see
:func:`peer_fields2cover`. Fields2Cover is never a dependency of the project: install it into the environment
yourself to run this.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from typing import Any

import numpy as np
import shapely
from common import cell, cpu_note

from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_model, points_box
from usvmission.routing.sailed import SailParams, sailed_path
from usvmission.routing.survey import SurveyParams, lay_lines, plan_survey
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile

VESSEL = VesselProfile(draft_m=2.0, under_keel_m=0.5, hazard_clearance_m=20.0)
SPACING_M = 20.0
AREAS = {  # name: (cells, ring of (lat, lon))
    "Severn mouth, Annapolis": (("US5MD1MC.000", "US4MD81M.000"),
                                [(38.930, -76.455), (38.930, -76.435), (38.945, -76.435), (38.945, -76.455)]),
    "Commencement Bay waterways, Tacoma": (("US5WA22M.000",),
                                           [(47.262, -122.437), (47.262, -122.415), (47.280, -122.415), (47.280, -122.437)]),
    "Put-in-Bay, South Bass Island": (("US5OH10M.000",),
                                      [(41.648, -82.830), (41.648, -82.805), (41.662, -82.805), (41.662, -82.830)]),
    "Burnett Inlet, Etolin Island": (("US5AK3MM.000",),
                                     [(56.060, -132.485), (56.060, -132.460), (56.075, -132.460), (56.075, -132.485)]),
}


def _areas():  # type: ignore[no-untyped-def]
    """Each area's name, closed ring and a fresh model round it (its build time too), charts read once an area."""
    for name, (cells, ring) in AREAS.items():
        chart = read_chart([cell(c) for c in cells])
        ring = [*ring, ring[0]]
        t0 = time.perf_counter()
        model = build_model(chart, VESSEL, parse_hex_side("50 m"), points_box(ring, 620.0))
        yield name, ring, model, time.perf_counter() - t0


def main() -> None:
    print(f"== survey lines at {SPACING_M:g} m: ours beside a plain boustrophedon over the polygon, {cpu_note()} ==")
    print(f"{'area':<36} {'km2':>5} {'nav':>5} {'lines km':>9} {'bound km':>9} {'cover':>6} {'plan s':>7} | "
          f"{'plain km':>8} {'unsafe m':>9} {'in clr m':>9} {'cover':>6}")
    for name, ring, model, built_s in _areas():
        t0 = time.perf_counter()
        survey = plan_survey(model, name, ring, SurveyParams(SPACING_M))
        planned = built_s + time.perf_counter() - t0
        x, y = model.frame.to_xy(np.array([p[1] for p in ring]), np.array([p[0] for p in ring]))
        polygon = shapely.Polygon(np.column_stack([x, y]))
        region = shapely.intersection(polygon, model.area.water)
        plain = shapely.MultiLineString([ln for ln in lay_lines(polygon, SPACING_M, survey.heading_deg)])
        free = model.exact.free
        unsafe = float(shapely.length(shapely.difference(plain, free)))
        in_clearance = float(shapely.length(shapely.difference(plain, model.area.water))) - unsafe
        sailable = shapely.intersection(plain, model.area.water)
        cover = float(shapely.area(shapely.intersection(shapely.buffer(sailable, SPACING_M / 2), region))) / shapely.area(region)
        bound = 1.10 * survey.navigable_m2 / SPACING_M
        print(f"{name:<36} {survey.area_m2 / 1e6:>5.2f} {survey.navigable_m2 / 1e6:>5.2f} {survey.line_length_m / 1e3:>9.2f} "
              f"{bound / 1e3:>9.2f} {survey.coverage:>6.1%} {planned:>7.2f} | {shapely.length(plain) / 1e3:>8.2f} "
              f"{unsafe:>9.0f} {in_clearance:>9.0f} {cover:>6.1%}")
    print("targets (issue 23): coverage >= 99 %, line length <= 1.10 x navigable area / spacing, a 2 km2 harbour area "
          "in <= 10 s")
    adaptive()
    contour()


def contour() -> None:
    """Lines along the depth contours beside parallel lines: how much of each line keeps to one charted depth."""
    from usvmission.routing.swath import depth_field, one_depth_share

    print(f"\n== lines along the depth contours (heading_deg = 'contour') beside parallel lines, {SPACING_M:g} m ==")
    print(f"{'area':<36} {'lines':>6} {'km':>7} {'cover':>6} {'one depth':>9} {'plan s':>7} | {'lines':>6} {'km':>7} "
          f"{'cover':>6} {'one depth':>9}")
    for name, ring, model, _ in _areas():
        field = depth_field(model)
        t0 = time.perf_counter()
        try:
            along = plan_survey(model, name, ring, SurveyParams(SPACING_M, "contour"))
        except Exception as exc:  # an area with no contour inside says so
            print(f"{name:<36} {exc}")
            continue
        took = time.perf_counter() - t0
        parallel = plan_survey(model, name, ring, SurveyParams(SPACING_M))
        print(f"{name:<36} {len(along.lines):>6} {along.line_length_m / 1e3:>7.2f} {along.coverage:>6.1%} "
              f"{one_depth_share(along.lines, field):>9.1%} {took:>7.2f} | {len(parallel.lines):>6} {parallel.line_length_m / 1e3:>7.2f} "
              f"{parallel.coverage:>6.1%} {one_depth_share(parallel.lines, field):>9.1%}")
    print("one depth: the share of line length run inside the one charted depth area (DEPARE/DRGARE) each line spends "
          "longest in, length-weighted")


def adaptive(swath_deg: float = 120.0, overlap: float = 0.1) -> None:
    """Depth-adaptive spacing: seafloor coverage by the swath at the charted depth, beside one fixed spacing."""
    from usvmission.routing.swath import depth_field, seafloor_coverage

    print(f"\n== depth-adaptive lines, swath {swath_deg:g} deg, overlap {overlap:g}: seafloor coverage (the swath at each "
          "stretch's charted depth, DEPARE DRVAL1) ==")
    print(f"{'area':<36} {'depth m':>11} {'lines':>6} {'km':>7} {'seafloor':>9} | {'fixed m':>7} {'lines':>6} {'km':>7} "
          f"{'seafloor':>9} | {'plain seafloor':>14}")
    for name, ring, model, _ in _areas():
        survey = plan_survey(model, name, ring, SurveyParams(swath_angle_deg=swath_deg, overlap=overlap))
        x, y = model.frame.to_xy(np.array([p[1] for p in ring]), np.array([p[0] for p in ring]))
        polygon = shapely.Polygon(np.column_stack([x, y]))
        region = shapely.intersection(polygon, model.area.water)
        field = depth_field(model)
        hits = field.tree.query(region, predicate="intersects")
        d = field.depth_m[hits]
        fixed = lay_lines(region, survey.fixed_spacing_m, survey.heading_deg)
        plain = [ln for ln in lay_lines(polygon, survey.fixed_spacing_m, survey.heading_deg)]
        sail = [np.array(shapely.get_coordinates(p)[[0, -1]]) for ln in plain
                for p in shapely.get_parts(shapely.intersection(shapely.LineString(ln), model.area.water))
                if shapely.get_type_id(p) == 1 and shapely.length(p) > 0]
        print(f"{name:<36} {np.nanmin(d):>5.1f}-{np.nanmax(d):<5.1f} {len(survey.lines):>6} "
              f"{survey.line_length_m / 1e3:>7.2f} {survey.seafloor_coverage:>9.1%} | {survey.fixed_spacing_m:>7.1f} "
              f"{len(fixed):>6} {sum(np.hypot(*(b - a)) for a, b in fixed) / 1e3:>7.2f} "
              f"{seafloor_coverage(fixed, region, field, swath_deg):>9.1%} | "
              f"{seafloor_coverage(sail, region, field, swath_deg):>14.1%}")
    print("fixed: the swath at the area's median charted depth; plain: a boustrophedon over the whole polygon at that "
          "spacing, only its stretches in navigable water counted. Published anchor (arXiv, May 2026): depth-adaptive "
          "92.8-99.3 %, plain boustrophedon 64-75 % on synthetic terrain, 92.8 % on real harbour data.")


def _covered(lines: list[np.ndarray], region: shapely.Geometry) -> float:
    """The share of ``region`` within half a spacing of the lines (flat ends), the same sum for both planners."""
    band = shapely.union_all(shapely.buffer([shapely.LineString(ln) for ln in lines], SPACING_M / 2, cap_style="flat"))
    return float(shapely.area(shapely.intersection(band, region)) / shapely.area(region))


def _outside(track: np.ndarray, model) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """Metres of ``track`` in unsafe water (outside the free water: land, too shallow, dangers, structures, closed
    areas) and within the hazard clearance but not unsafe."""
    line = shapely.LineString(track)
    unsafe = float(shapely.length(shapely.difference(line, model.exact.free)))
    return unsafe, float(shapely.length(shapely.difference(line, model.area.water))) - unsafe


def _f2c_cells(f2c, field: shapely.Geometry):  # type: ignore[no-untyped-def]
    """The field as Fields2Cover cells: each part of at least a spacing squared, outer ring counter-clockwise, with
    its holes."""
    from shapely.geometry.polygon import orient

    def ring(coords) -> object:  # type: ignore[no-untyped-def]
        return f2c.LinearRing(f2c.VectorPoint([f2c.Point(float(x), float(y)) for x, y in np.asarray(coords)]))

    cells = f2c.Cells()
    for poly in shapely.get_parts(field):
        if shapely.area(poly) < SPACING_M ** 2:
            continue
        poly = orient(poly, 1.0)
        cell = f2c.Cell(ring(poly.exterior.coords))
        for hole in poly.interiors:
            cell.addRing(ring(hole.coords))
        cells.addGeometry(cell)
    return cells


def _f2c_plan(f2c, field: shapely.Geometry, headland_m: float):  # type: ignore[no-untyped-def]
    """Fields2Cover's pipeline on ``field``: a constant headland, brute-force swath angle per cell, its route
    planner (swaths joined along the headland's middle), Dubins turns at the vessel's radius. Its swath lines, its
    path (as points) and the seconds its own calls took (the field handed over and the path read back not
    counted)."""
    robot = f2c.Robot(2.0, SPACING_M)
    robot.setMinTurningRadius(VESSEL.min_turn_radius_m)
    cells = _f2c_cells(f2c, field)
    t0 = time.perf_counter()
    headland = f2c.HG_Const_gen()
    middle = headland.generateHeadlands(cells, headland_m / 2)
    inner = headland.generateHeadlands(cells, headland_m)
    swaths = f2c.SG_BruteForce().generateBestSwaths(f2c.OBJ_NSwath(), SPACING_M, inner)
    if swaths.sizeTotal() < 2:  # one swath: nothing to order (its snake order crashes on it)
        return [], np.empty((0, 2)), time.perf_counter() - t0
    route = f2c.RP_RoutePlannerBase().genRoute(middle, swaths)
    path = f2c.PP_PathPlanning().planPath(robot, route, f2c.PP_DubinsCurves())
    took = time.perf_counter() - t0
    lines = [shapely.get_coordinates(shapely.from_wkt(swaths.getSwath(j).getPath().exportToWkt()))
             for j in range(swaths.sizeTotal())]
    return lines, shapely.get_coordinates(shapely.from_wkt(path.toLineString().exportToWkt())), took


def peer_fields2cover(ours_only: bool = False) -> None:
    """
    Our surveys beside Fields2Cover's (issue 32 part 4), same areas, spacing (20 m) and turn radius (the vessel's).

    Fields2Cover is given the area's navigable water at the clearance (with its holes; the very water our lines
    are laid in) as its field, eroded 1 m and simplified to 1 m so that it stays inside, with a headland of one
    and of two turn radii. For each: the share of that water within half a spacing of a survey line; the whole
    path (lines, turns and transits) per km2 covered; planning time (ours: ``plan_survey`` on a model built
    before, the same chart work the peer is handed for free; then with the model's build); and the metres of the
    path in unsafe water and within the clearance, both as planned and as sailed (the waypoints flown with
    the vessel's turn radius and arrived radius, as ``check`` judges them; the peer's path given as waypoints
    where it bends by more than 0.5 m). ``usvmission rim`` is ours with ``perimeter`` (the rings round the edge
    of the water sailed first; their swath counted). ``ours_only``: our rows alone, where the peer is not
    installed (both planners are deterministic, so the path columns compare with the peer's from another run).
    """
    f2c: Any = None
    if not ours_only:
        try:
            import fields2cover as f2c
        except ImportError:
            sys.exit("--peer fields2cover needs the fields2cover package in this environment (an optional peer, never "
                     "a dependency: README, 'Surveys against Fields2Cover'); --ours prints our rows alone")
    sail = SailParams(VESSEL.cruise_speed_mps, VESSEL.min_turn_radius_m, VESSEL.arrived_radius_m)
    r = VESSEL.min_turn_radius_m
    peer = "our rows alone" if f2c is None else f"ours beside Fields2Cover {getattr(f2c, '__version__', '')}"
    print(f"== surveys at {SPACING_M:g} m, turn radius {r:g} m: {peer}, "
          f"{cpu_note()}, load {os.getloadavg()[0]:.2f} ==")
    print(f"{'area':<36} {'planner':<18} {'cover':>6} {'path km':>8} {'km/km2':>7} {'plan s':>7} "
          f"{'unsafe m':>9} {'in clr m':>9} {'sailed unsafe':>13} {'sailed in clr':>13}")
    ratios: list[tuple[float, float]] = []
    for name, ring, model, built_s in _areas():
        x, y = model.frame.to_xy(np.array([p[1] for p in ring]), np.array([p[0] for p in ring]))
        region = shapely.intersection(shapely.Polygon(np.column_stack([x, y])), model.area.water)
        rows = []
        t0 = time.perf_counter()
        survey = plan_survey(model, name, ring, SurveyParams(SPACING_M))
        took = time.perf_counter() - t0
        rows.append(("usvmission", list(survey.lines), survey.path_xy, took, f"{took:.2f}/{took + built_s:.1f}"))
        t0 = time.perf_counter()
        rim = plan_survey(model, name, ring, SurveyParams(SPACING_M, perimeter=True))
        took = time.perf_counter() - t0
        rows.append(("usvmission rim", [*rim.lines, *rim.perimeter_lines], rim.path_xy, took, f"{took:.2f}"))
        field = shapely.simplify(shapely.buffer(region, -1.0), 1.0)
        for k in (1, 2) if f2c is not None else ():
            lines, path, took = _f2c_plan(f2c, field, k * r)
            rows.append((f"F2C headland {k * r:g} m", lines, path, took, f"{took:.2f}"))
        figures = []
        for planner, lines, path, took, shown in rows:
            if len(path) < 2:
                print(f"{name:<36} {planner:<18} no path (one swath or none)")
                figures.append(None)
                continue
            cover = _covered(lines, region)
            length_km = float(np.hypot(*np.diff(path, axis=0).T).sum()) / 1e3
            per_km2 = length_km / (cover * shapely.area(region) / 1e6)
            waypoints = path if planner.startswith("usvmission") else shapely.get_coordinates(
                shapely.simplify(shapely.LineString(path), 0.5))
            track, _ = sailed_path(waypoints, sail)
            unsafe, clr = _outside(path, model)
            s_unsafe, s_clr = _outside(track, model)
            figures.append((per_km2, took))
            print(f"{name:<36} {planner:<18} {cover:>6.1%} {length_km:>8.2f} {per_km2:>7.1f} {shown:>7} "
                  f"{unsafe:>9.0f} {clr:>9.0f} {s_unsafe:>13.0f} {s_clr:>13.0f}", flush=True)
        ours, peers = figures[0], [f for f in figures[2:] if f is not None]
        if ours is not None and peers:
            best = min(peers)  # the peer's shorter path per km2
            ratios.append((ours[0] / best[0], ours[1] / best[1]))
    if ratios:
        per_km2, took = np.array(ratios).T
        print(f"ours / the peer's shorter path (same run): path per km2 covered mean {per_km2.mean():.2f}, worst "
              f"{per_km2.max():.2f}; planning time mean {took.mean():.2f}, worst {took.max():.2f}; load now "
              f"{os.getloadavg()[0]:.2f}")
    print("targets (issue 32): coverage >= 99 %, 0 m of the path in unsafe water, path per km2 covered at most the "
          "peer's, faster. plan s for ours: survey on a built model / with the model's build.")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument("--peer", choices=["fields2cover"], help="compare with a peer instead of the default tables")
    parser.add_argument("--ours", action="store_true", help="with --peer: our rows of its table alone, without the peer")
    args = parser.parse_args()
    if args.peer == "fields2cover":
        peer_fields2cover(args.ours)
    else:
        main()
