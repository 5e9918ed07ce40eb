"""Command-line handler for ``usvmission survey``: one survey area's lines over navigable water, as a mission."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from usvmission.cli.common import (
    LatLon,
    add_tide_options,
    add_vessel_args,
    builder_from_args,
    chart_from_args,
    current_arg,
    policy_from_args,
    print_json,
    tide_args,
    vessel_from_args,
)
from usvmission.errors import InputError
from usvmission.mission.actions import LineAction, parse_line_action
from usvmission.mission.formats.area import read_area

if TYPE_CHECKING:
    from usvmission.spec import MissionSpec

def cmd_survey(args: argparse.Namespace) -> int:
    """
    ``usvmission survey AREA CHART... --line-spacing-m S [-o OUT]``: a mission spec of one ``[[survey]]``
    (:func:`survey_spec`), planned and written as ``plan`` plans and writes it.
    """
    import shapely

    from usvmission.cli.plan import write_plan
    from usvmission.cli.progress import bar_callback
    from usvmission.planner import plan
    from usvmission.routing.survey import CONTOUR, SurveyError

    spec = survey_spec(args)
    name = spec.name
    chart = chart_from_args(args)
    update, close = bar_callback()
    try:
        result = plan(spec, progress=update, chart=chart, builder=builder_from_args(args))
    except SurveyError as exc:
        raise InputError(str(exc)) from None
    finally:
        close()
    out = Path(args.output) if args.output else Path("out") / name
    report, missions = write_plan(result, out)
    if args.json:
        print_json(report)
        return 0
    survey, vessel, own_check = result.surveys[0], spec.vessel, result.check
    spacing = "depth-adaptive spacing" if survey.seafloor_coverage is not None else f"{args.line_spacing_m:g} m"
    along = "along the depth contours" if survey.pattern == CONTOUR else f"heading {survey.heading_deg:.0f} deg"
    rim = (f", after {len(survey.perimeter_lines)} perimeter ring(s) ({survey.perimeter_m / 1000:.2f} km)"
           if survey.perimeter_lines else "")
    cross = (f", then {len(survey.cross_lines)} cross lines ({survey.cross_line_m / 1000:.2f} km) at "
             f"{args.cross_spacing_m:g} m") if survey.cross_lines else ""
    print(f"survey {name}: {len(survey.lines)} lines at {spacing}, {along}; "
          f"{survey.line_length_m / 1000:.2f} km of line, {survey.transit_m / 1000:.2f} km of transit between them"
          f"{rim}{cross}")
    band = (f" (the band within the {vessel.hazard_clearance_m:g} m clearance is not surveyed)"
            if (survey.coverage_to_contour or 1.0) < 0.9995 else "")
    to_contour = f"; {survey.coverage_to_contour:.1%} of it to the safety contour{band}" \
        if survey.coverage_to_contour else ""
    print(f"coverage {survey.coverage:.1%} of the navigable water in the area ({survey.navigable_m2 / 1e6:.3f} of "
          f"{survey.area_m2 / 1e6:.3f} km2 navigable){to_contour}; about {report['duration_s'] / 3600:.2f} h at "
          f"{vessel.cruise_speed_mps:g} m/s, {report['distance_nmi']:.2f} nmi in all")
    outside = sum(float(shapely.area(g)) for cause, g in survey.uncovered_parts if cause == "outside the charts")
    if outside > 0.005 * survey.area_m2:
        print(f"warning: {outside / survey.area_m2:.0%} of the area ({outside / 1e6:.3f} km2) lies outside the charts "
              "read: it is not surveyed", file=sys.stderr)
    for f in own_check.warnings if own_check else ():  # the areas with special conditions and coarse zones it crosses
        if f.object_class == "M_QUAL":
            print(f"warning: the survey runs {f.rule}", file=sys.stderr)
        elif f.object_class and not f.attributes.get("as_sailed"):
            name_ = f" {f.name!r}" if f.name else ""
            print(f"warning: the survey {f.rule.replace('passes', 'crosses', 1)}{name_} ({f.object_class})",
                  file=sys.stderr)
    if own_check and own_check.alarms:
        print(f"warning: `usvmission check` of this survey finds {len(own_check.alarms)} alarm(s): run it for the "
              "list", file=sys.stderr)
    if survey.seafloor_coverage is not None:
        print(f"seafloor coverage {survey.seafloor_coverage:.1%} (swath {args.swath_angle_deg:g} deg at the charted depth, "
              f"DEPARE DRVAL1); fixed {survey.fixed_spacing_m:.1f} m spacing (the swath at the median depth) would "
              f"cover {survey.fixed_seafloor_coverage:.1%}")
    if survey.skipped:
        print(f"warning: {survey.skipped} line(s) could not be reached from the start and are left out", file=sys.stderr)
    if survey.trimmed_turns or survey.unfit_turns:  # once, not once a turn
        fitted = (f"{survey.trimmed_turns} line end(s) pulled back so the turn, sailed at the "
                  f"{vessel.min_turn_radius_m:g} m turn radius, stays in the water") if survey.trimmed_turns else ""
        left = (f"{survey.unfit_turns} turn(s) still leave it as sailed (`usvmission check` names them; a wider "
                "--line-spacing-m or a smaller --min-turn-radius-m, if the boat turns tighter, helps)") \
            if survey.unfit_turns else ""
        print(f"{'warning' if survey.unfit_turns else 'note'}: {'; '.join(t for t in (fitted, left) if t)}",
              file=sys.stderr)
    if survey.dead_end_pieces:
        print(f"note: {survey.dead_end_pieces} line(s) left out: each runs into a corner where no turn out of it, "
              f"at the {vessel.min_turn_radius_m:g} m turn radius, fits in the water", file=sys.stderr)
    if survey.short_pieces:
        print(f"note: {survey.short_pieces} piece(s) of line shorter than the turn radius (or the spacing, if less) "
              "are left out, between reefs or dangers: each would cost two turns for a few metres", file=sys.stderr)
    if len(missions) > 1:
        print(f"note: {report['waypoint_count']} waypoints exceed the {args.item_limit}-item limit: {len(missions)} "
              "missions, each starting where the last ended", file=sys.stderr)
    print(f"wrote {out}/ ({', '.join(sorted(Path(p).name for p in report['files'].values()))})")
    return 0


def survey_spec(args: argparse.Namespace) -> MissionSpec:
    """
    The mission spec ``survey``'s arguments stand for: one ``[[survey]]``, the start at ``--from`` (else at the
    first line) and no goal (the mission ends at the last line), as a spec file would give it to ``plan``.
    """
    from usvmission.routing.network import Point
    from usvmission.routing.survey import CONTOUR, SurveyParams
    from usvmission.spec import MissionSpec, SurveySpec
    from usvmission.units import parse_hex_side

    name = args.name or Path(args.area_file).stem
    if args.item_limit < 5:  # home, a speed change, a waypoint and the sensor on and off
        raise InputError(f"survey {name!r}: --item-limit must be at least 5, got {args.item_limit}")
    if args.swath_angle_deg is None and args.line_spacing_m is None:
        raise InputError(f"survey {name!r}: give --line-spacing-m, or --swath-angle-deg for depth-adaptive spacing")
    if args.line_spacing_m is not None and not (math.isfinite(args.line_spacing_m) and args.line_spacing_m > 0):
        raise InputError(f"survey {name!r}: --line-spacing-m must be > 0, got {args.line_spacing_m:g}")
    try:  # checked as the planner will take them
        SurveyParams(args.line_spacing_m or 0.0, None, args.swath_angle_deg, args.overlap, args.lead_in_m,
                     args.run_out_m, args.cross_spacing_m)
        side = parse_hex_side(args.hex_side)
    except ValueError as exc:
        raise InputError(f"survey {name!r}: {exc}") from None
    heading: float | str | None = (None if args.heading_deg == "auto" else
                                   CONTOUR if args.heading_deg == CONTOUR else _heading(args.heading_deg, name))
    area = read_area(Path(args.area_file), name)
    survey = SurveySpec(name, tuple(tuple(tuple(r) for r in rings) for rings in area), args.line_spacing_m or 0.0,
                        heading, args.swath_angle_deg, args.overlap, args.lead_in_m, args.line_start, args.line_end,
                        args.run_out_m, args.cross_spacing_m, args.perimeter)
    start = Point("start", *args.from_) if args.from_ else Point("start", math.nan, math.nan)
    tide, depart = tide_args(args)
    return MissionSpec(name, tuple(Path(c) for c in args.charts), vessel_from_args(args), side, start, None, (),
                       mission={"item_limit": args.item_limit, "fence": not args.no_fence},
                       source=Path(args.area_file), areas=policy_from_args(args), surveys=(survey,),
                       start_at_survey=args.from_ is None, tide_file=tide, depart_s=depart,
                       current=current_arg(args))


def _heading(text: str, name: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"survey {name!r}: --heading-deg must be 'auto', 'contour' or degrees, got {text!r}") from None
    if not math.isfinite(value):
        raise InputError(f"survey {name!r}: --heading-deg must be finite, got {text!r}")
    return value


def line_action(text: str) -> LineAction:
    """``NAME,P1[,P2[,P3]]``: a :class:`~usvmission.mission.actions.LineAction` (argparse type)."""
    try:
        return parse_line_action(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_commands(sub: Any) -> None:
    """Register ``survey``."""
    p = sub.add_parser("survey", help="lay a survey's parallel lines over the navigable water of an area, as a mission")
    p.add_argument("area_file", metavar="AREA", help="the area: a .geojson, .kml or .gpx polygon")
    p.add_argument("charts", nargs="+", metavar="CHART", help="chart files, folders or exchange sets")
    p.add_argument("--line-spacing-m", type=float, default=None,
                   help="distance between neighbouring lines, metres (default: none; give this or --swath-angle-deg)")
    p.add_argument("--swath-angle-deg", type=float, default=None,
                   help="the sonar's full swath angle: lines spaced by its swath 2 d tan(angle/2) at the charted depth d "
                        "(DEPARE DRVAL1, the shallowest met along the line; default: none, fixed spacing)")
    p.add_argument("--lead-in-m", type=float, default=0.0,
                   help="a straight run-in of this many metres before each line, along it, where the water allows "
                        "(default 0)")
    p.add_argument("--run-out-m", type=float, default=0.0,
                   help="a straight run-out of this many metres past each line's end, along it, where the water allows; "
                        "the sensor is off on it and the turn comes after it (default 0)")
    p.add_argument("--cross-spacing-m", type=float, default=0.0,
                   help="cross lines (tie lines for the sonar's quality control) at this spacing, square to the main "
                        "lines, sailed after them and reported apart (default 0: none)")
    p.add_argument("--perimeter", action="store_true",
                   help="sail the edge of the area's navigable water first: rings half a line spacing inside the "
                        "clearance and a spacing apart, enough to cover two turn radii, so the band the lines' ends "
                        "leave for their turns is surveyed too (default: off)")
    p.add_argument("--overlap", type=float, default=0.1,
                   help="share of a swath overlapping its neighbour's, with --swath-angle-deg (default 0.1)")
    p.add_argument("--heading-deg", default="auto",
                   help="direction of the lines, degrees true; 'auto': the fewest lines, then the least length; "
                        "'contour': along the charted depth contours, each line at a constant distance from the "
                        "isobath with the most length in the area (default auto)")
    p.add_argument("--from", dest="from_", action=LatLon, default=None, metavar="LAT,LON",
                   help="where the boat starts (default: the first line's start)")
    p.add_argument("--name", default=None, help="the survey's name (default: the area file's name)")
    p.add_argument("--no-fence", action="store_true", help="write the missions without a geofence")
    p.add_argument("--item-limit", type=int, default=655,
                   help="mission items the vehicle holds; more are split into several missions (default 655, Rover)")
    p.add_argument("--line-start", type=line_action, default=None, metavar="CMD,P1[,P2[,P3]]",
                   help="a command at each line's start, e.g. DO_SET_RELAY,0,1 (relay 0 on), DO_SET_SERVO,9,1900 or "
                        "DO_SET_CAM_TRIGG_DIST,5 (trigger every 5 m)")
    p.add_argument("--line-end", type=line_action, default=None, metavar="CMD,P1[,P2[,P3]]",
                   help="a command at each line's end, e.g. DO_SET_RELAY,0,0 or DO_SET_CAM_TRIGG_DIST,0")
    p.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
    p.add_argument("-o", "--output", metavar="DIR", help="output folder (default out/NAME)")
    add_vessel_args(p)
    add_tide_options(p)
    p.set_defaults(handler=cmd_survey)
