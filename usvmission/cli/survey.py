"""Command-line handler for ``usvmission survey``: one survey area's lines over navigable water, as a mission."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from usvmission.cli.common import (
    LatLon,
    add_vessel_args,
    builder_from_args,
    chart_from_args,
    policy_from_args,
    print_json,
    vessel_from_args,
)
from usvmission.errors import InputError
from usvmission.mission.actions import LineAction, parse_line_action
from usvmission.mission.formats.area import read_area

#: Margin (m) of the model round a survey area, beyond the clearance, so transits may go round what is near.
AREA_MARGIN_M = 600.0


def cmd_survey(args: argparse.Namespace) -> int:
    """``usvmission survey AREA CHART... --line-spacing-m S [-o OUT]``."""
    import shapely

    from usvmission.atomic import file_set, write_text
    from usvmission.grid.model import build_model, points_box
    from usvmission.mission.files import write_mission_files
    from usvmission.mission.routepoints import RoutePoint
    from usvmission.output.plot import survey_picture
    from usvmission.routing.survey import (
        CONTOUR,
        SurveyError,
        SurveyParams,
        area_polygon,
        plan_survey,
    )
    from usvmission.units import parse_hex_side

    name = args.name or Path(args.area_file).stem
    if args.item_limit < 5:  # home, a speed change, a waypoint and the sensor on and off
        raise InputError(f"survey {name!r}: --item-limit must be at least 5, got {args.item_limit}")
    if args.swath_angle_deg is None and args.line_spacing_m is None:
        raise InputError(f"survey {name!r}: give --line-spacing-m, or --swath-angle-deg for depth-adaptive spacing")
    if args.line_spacing_m is not None and not (math.isfinite(args.line_spacing_m) and args.line_spacing_m > 0):
        raise InputError(f"survey {name!r}: --line-spacing-m must be > 0, got {args.line_spacing_m:g}")
    try:
        params = SurveyParams(args.line_spacing_m or 0.0, None, args.swath_angle_deg, args.overlap, args.lead_in_m,
                              args.run_out_m, args.cross_spacing_m)
    except ValueError as exc:
        raise InputError(f"survey {name!r}: {exc}") from None
    heading: float | str | None = (None if args.heading_deg == "auto" else
                                   CONTOUR if args.heading_deg == CONTOUR else _heading(args.heading_deg, name))
    params = replace(params, heading_deg=heading)
    parts = read_area(Path(args.area_file), name)
    t0 = time.perf_counter()
    chart = chart_from_args(args)
    vessel = vessel_from_args(args)
    pts = [p for rings in parts for p in rings[0]] + ([args.from_] if args.from_ else [])
    box = points_box(pts, AREA_MARGIN_M + vessel.hazard_clearance_m)
    cw, cs, ce, cn = (float(v) for v in shapely.bounds(chart.coverage()))
    box = (max(box[0], cw), max(box[1], cs), min(box[2], ce), min(box[3], cn))
    if not (box[0] < box[2] and box[1] < box[3]):
        raise InputError(f"survey {name!r}: the polygon lies outside the charts' coverage")
    build = builder_from_args(args) or build_model
    model = build(chart, vessel, parse_hex_side(args.hex_side), box, 0, policy_from_args(args))
    try:
        survey = plan_survey(model, name, parts, params, args.from_)
    except SurveyError as exc:
        raise InputError(str(exc)) from None
    planned_s = time.perf_counter() - t0
    from usvmission.cli.check import sail_params_of
    from usvmission.routing.check import check_route

    path_lon, path_lat = model.frame.to_lonlat(survey.path_xy[:, 0], survey.path_xy[:, 1])
    own_check = check_route(chart, vessel, list(zip(path_lat.tolist(), path_lon.tolist())),
                            policy=policy_from_args(args), area=model.area, sailed=sail_params_of(vessel))
    lon, lat = model.frame.to_lonlat(survey.path_xy[:, 0], survey.path_xy[:, 1])
    points = [RoutePoint(float(a), float(b), arrived_radius_m=vessel.arrived_radius_m) for a, b in zip(lat, lon)]
    starts = {s for s, _ in survey.line_points}
    ends = {e for _, e in survey.line_points}
    chunks = _missions(points, starts, ends, args.line_start, args.line_end, args.item_limit, vessel.cruise_speed_mps)
    chunks, fence_notes = _with_fences(model, chunks, vessel, not args.no_fence)
    report: dict[str, Any] = {"survey": [survey.as_dict()], "planned_s": round(planned_s, 2), "missions": len(chunks),
                              "fences": fence_notes, "check": own_check.as_dict()}
    out = Path(args.output) if args.output else Path("out") / name
    with file_set(out) as stage:
        files = {}
        for k, chunk in enumerate(chunks, 1):
            stem = stage / (name if len(chunks) == 1 else f"{name}-{k}")
            mission = chunk
            files.update({f"{fmt}{'' if len(chunks) == 1 else k}": p for fmt, p in
                          write_mission_files(mission, stem, ("plan", "waypoints", "gpx", "rtz"),
                                              xtd_m=vessel.hazard_clearance_m).items()})
        survey_picture(model, stage / f"{name}.png", area_polygon(model, name, parts), (*survey.lines, *survey.cross_lines),
                       survey.path_xy,
                       survey.uncovered_parts,
                       f"{name}: {len(survey.lines)} lines, {survey.coverage:.1%} of the navigable water covered")
        files["png"] = stage / f"{name}.png"
        report["files"] = {k: str(out / p.name) for k, p in files.items()}
        write_text(stage / f"{name}.json", json.dumps(report, indent=1))
    if args.json:
        print_json(report)
        return 0
    spacing = "depth-adaptive spacing" if survey.seafloor_coverage is not None else f"{args.line_spacing_m:g} m"
    along = "along the depth contours" if survey.pattern == CONTOUR else f"heading {survey.heading_deg:.0f} deg"
    cross = (f", then {len(survey.cross_lines)} cross lines ({survey.cross_line_m / 1000:.2f} km) at "
             f"{args.cross_spacing_m:g} m") if survey.cross_lines else ""
    print(f"survey {name}: {len(survey.lines)} lines at {spacing}, {along}; "
          f"{survey.line_length_m / 1000:.2f} km of line, {survey.transit_m / 1000:.2f} km of transit{cross}")
    band = (f" (the band within the {vessel.hazard_clearance_m:g} m clearance is not surveyed)"
            if (survey.coverage_to_contour or 1.0) < 0.9995 else "")
    to_contour = f"; {survey.coverage_to_contour:.1%} of it to the safety contour{band}" \
        if survey.coverage_to_contour else ""
    print(f"coverage {survey.coverage:.1%} of the navigable water in the area ({survey.navigable_m2 / 1e6:.3f} of "
          f"{survey.area_m2 / 1e6:.3f} km2 navigable){to_contour}; about {survey.duration_s / 3600:.2f} h at "
          f"{vessel.cruise_speed_mps:g} m/s")
    outside = sum(float(shapely.area(g)) for cause, g in survey.uncovered_parts if cause == "outside the charts")
    if outside > 0.005 * survey.area_m2:
        print(f"warning: {outside / survey.area_m2:.0%} of the area ({outside / 1e6:.3f} km2) lies outside the charts "
              "read: it is not surveyed", file=sys.stderr)
    for f in own_check.warnings:  # the areas with special conditions and coarse zones of confidence it crosses
        if f.object_class == "M_QUAL":
            print(f"warning: the survey runs {f.rule}", file=sys.stderr)
        elif f.object_class and not f.attributes.get("as_sailed"):
            name_ = f" {f.name!r}" if f.name else ""
            print(f"warning: the survey {f.rule.replace('passes', 'crosses', 1)}{name_} ({f.object_class})",
                  file=sys.stderr)
    if own_check.alarms:
        print(f"warning: `usvmission check` of this survey finds {len(own_check.alarms)} alarm(s): run it for the "
              "list", file=sys.stderr)
    if survey.seafloor_coverage is not None:
        print(f"seafloor coverage {survey.seafloor_coverage:.1%} (swath {args.swath_angle_deg:g} deg at the charted depth, "
              f"DEPARE DRVAL1); fixed {survey.fixed_spacing_m:.1f} m spacing (the swath at the median depth) would "
              f"cover {survey.fixed_seafloor_coverage:.1%}")
    if survey.skipped:
        print(f"warning: {survey.skipped} line(s) could not be reached from the start and are left out", file=sys.stderr)
    if survey.trimmed_turns or survey.unfit_turns:  # once, not once a turn
        v = model.vessel
        fitted = (f"{survey.trimmed_turns} line end(s) pulled back so the turn, sailed at the {v.min_turn_radius_m:g} m "
                  "turn radius, stays in the water") if survey.trimmed_turns else ""
        left = (f"{survey.unfit_turns} turn(s) still leave it as sailed (`usvmission check` names them; a wider "
                "--line-spacing-m or a smaller --min-turn-radius-m, if the boat turns tighter, helps)") \
            if survey.unfit_turns else ""
        print(f"{'warning' if survey.unfit_turns else 'note'}: {'; '.join(t for t in (fitted, left) if t)}",
              file=sys.stderr)
    if len(chunks) > 1:
        print(f"note: {len(points)} waypoints exceed the {args.item_limit}-item limit: {len(chunks)} missions, each "
              "starting where the last ended", file=sys.stderr)
    print(f"wrote {out}/ ({', '.join(sorted(p.name for p in files.values()))}, {name}.json)")
    return 0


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


def _missions(points: list[Any], starts: set[int], ends: set[int], on: LineAction | None, off: LineAction | None,
              item_limit: int, speed_mps: float) -> tuple[Any, ...]:
    """
    The survey's missions: home, a speed change, then a waypoint per point, the line-start action after each
    line's first point and the line-end action after its last; beyond ``item_limit`` items, split
    (:func:`~usvmission.mission.split.split_mission`).
    """
    from usvmission.mission.items import Mission, MissionItem, renumber, to_e7, waypoint
    from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
    from usvmission.mission.split import split_mission

    home = points[0]
    items = [MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=to_e7(home.lat_deg), y=to_e7(home.lon_deg)),
             MissionItem(0, MavFrame.MISSION, MavCmd.DO_CHANGE_SPEED, param1=1.0, param2=speed_mps, param3=-1.0)]
    if 0 in starts and on:  # the first line may start where the boat does
        items.append(on.item())
    for k, p in enumerate(points[1:], 1):
        items.append(waypoint(p.lat_deg, p.lon_deg, 0.0, p.arrived_radius_m))
        if k in starts and on:
            items.append(on.item())
        elif k in ends and off:
            items.append(off.item())
    mission = Mission(home.lat_deg, home.lon_deg, renumber(items, MissionType.MISSION), cruise_speed_mps=speed_mps)
    return split_mission(mission, item_limit, [(on.item(), off.item() if off else None)] if on else [])


def _with_fences(model: Any, chunks: tuple[Any, ...], vessel: Any, fence: bool) -> tuple[tuple[Any, ...],
                                                                                       list[dict[str, Any]]]:
    """
    Each survey mission with the geofence of its own part (as ``plan`` builds it: no charted land inside), a
    rally point where it starts, and the vehicle parameters it expects (so ``upload --set-params`` has its .param).
    """
    from dataclasses import replace as with_

    from usvmission.mission.export import own_fence, rally_items
    from usvmission.mission.items import MissionParams, vehicle_parameters

    params = MissionParams()
    out, notes = [], []
    for chunk in chunks:
        items: tuple[Any, ...] = ()
        if fence:
            items, fences = own_fence(model, chunk, params)
            notes.append({"fence_bytes": fences.storage_bytes, "fence_margin_m": fences.margin_m,
                          "fence_polygons": len(fences.inclusion) + len(fences.exclusion),
                          "fence_left_out": len(fences.left_out)})
        out.append(with_(chunk, fence=items, rally=rally_items([(chunk.home_lat_deg, chunk.home_lon_deg)]),
                         vehicle_params=vehicle_parameters(vessel, fence=bool(items))))
    return tuple(out), notes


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
    p.set_defaults(handler=cmd_survey)
