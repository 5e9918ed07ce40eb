"""
Survey areas (issue 23): our lines over the navigable water beside a plain boustrophedon over the polygon, on
the same real polygons and the same line spacing (20 m), draft 2 m, clearance 20 m.

The plain pattern is what QGroundControl's Survey and Mission Planner's Survey (Grid) lay: parallel lines
across the whole polygon, at our chosen heading, knowing nothing of the water. For each: metres of line over
land, water too shallow for the draft, or within 1 m of a charted danger or structure (the free water with no
clearance at all); metres within the 20 m clearance; the share of the navigable water within half a spacing
of a line (for the plain pattern counting only its line that lies in navigable water, the rest not being
sailable); planning time per area (a fresh model each, charts read once).
"""

from __future__ import annotations

import time

import numpy as np
import shapely
from common import cell, cpu_note

from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_model, points_box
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


if __name__ == "__main__":
    main()
