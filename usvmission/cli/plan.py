"""Command-line handlers for planning: route, tour, plan, export."""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

from usvmission.atomic import file_set
from usvmission.cli.common import (
    LatLon,
    add_chart_options,
    add_tide_options,
    add_vessel_args,
    add_vessel_options,
    bbox,
    builder_from_args,
    cache_from_args,
    chart_from_args,
    chart_key_from_args,
    current_arg,
    policy_from_args,
    print_json,
    tide_args,
    vessel_from_args,
)
from usvmission.errors import InputError, UsvMissionError
from usvmission.mission.files import (
    build_mission,
    build_missions,
    fence_report,
    mission_params,
    mission_summary,
    read_mission_file,
    write_mission_files,
)
from usvmission.tour.limits import AUTO_EXACT_MAX_TASKS, MATRIX_FORMAT, MAX_EXACT_TASKS


def cmd_route(args: argparse.Namespace) -> int:
    """
    ``usvmission route CHART... --from LAT,LON --to LAT,LON``.

    With the cache, the answer (the JSON, the chart's notes) is kept under the charts' bytes and every option that
    shapes it, so the same route asked again is answered without reading the charts or searching
    (``timings_s.cached`` says ``route``); with ``-o`` the model is loaded (from the cache) to draw the files.
    """
    from usvmission.cli.progress import warn

    cache = cache_from_args(args)
    t0 = time.perf_counter()
    key = None
    if cache is not None:  # every input of the answer: charts, vessel, grid, policy, points, method
        key = (chart_key_from_args(args), vessel_from_args(args), args.hex_side, args.bbox, policy_from_args(args),
               args.from_, args.to, args.method, args.no_smooth, tide_args(args), args.current)
    found = cache.get("route", key) if cache is not None and not args.output else None
    if found is not None:
        notes, data = found
        for note in notes:
            warn(note)
        data = {**data, "timings_s": {"lookup": time.perf_counter() - t0, "cached": ["route"]}}
        return _print_route(args, data, [])
    chart, data, written = _route(args)
    if cache is not None:
        cache.put("route", key, (list(chart.notes), data))
    return _print_route(args, data, written)


def _route(args: argparse.Namespace) -> tuple[Any, dict[str, Any], list[str]]:
    """Plan the route of ``usvmission route``: the charts, its JSON answer and the files written."""
    from usvmission.cli.progress import compile_notice
    from usvmission.grid.model import Model, build_for_points
    from usvmission.routing.passage import passage
    from usvmission.routing.route import Route, plan_route
    from usvmission.routing.tidal import tide_vessel, voyage_tide
    from usvmission.tide.current import sail_times_s
    from usvmission.units import parse_hex_side

    compile_notice()
    square = {"square4": 4, "square8": 8}.get(args.method, 0)
    t0 = time.perf_counter()
    chart = chart_from_args(args)
    t1 = time.perf_counter()

    def attempt(m: Model) -> Route:
        return plan_route(m, args.from_, args.to, args.method, smooth=not args.no_smooth)

    vessel = vessel_from_args(args)
    tide_file, depart = tide_args(args)
    current = current_arg(args)
    clock = None
    span = 0.0
    if tide_file is not None:  # every depth with the lowest water of the voyage, planned again where it is longer
        from usvmission.planner import FIRST_TIDE_SPAN_S
        from usvmission.tide.clock import chart_clock
        from usvmission.tide.source import read_tide

        clock = chart_clock(read_tide(tide_file), chart.cells)
        from usvmission.geo import geodesic_distance_m

        straight = geodesic_distance_m(args.from_[1], args.from_[0], args.to[1], args.to[0])
        span = max(600.0, 2.0 * straight / vessel.cruise_speed_mps) if straight > 0 else FIRST_TIDE_SPAN_S
    for _ in range(3):
        v = tide_vessel(vessel, clock, depart, depart + span) if clock is not None else vessel
        model, route = build_for_points(chart, v, parse_hex_side(args.hex_side), [args.from_, args.to],
                                        attempt, args.bbox, square, policy_from_args(args), builder_from_args(args))
        times = sail_times_s(route.waypoints_latlon, depart or 0.0, v.cruise_speed_mps, current)
        duration = times[-1][1] - times[0][0] if times else 0.0
        if clock is None or duration <= span:
            break
        span = 1.1 * duration
    t2 = time.perf_counter()
    cache = getattr(args, "_cache", None)
    timings = {"chart": t1 - t0, "grid": t2 - t1 - sum(route.timings_s.values()), **route.timings_s}
    if cache is not None:
        timings["cached"] = sorted(set(cache.hits))  # type: ignore[assignment]
    written: list[str] = []
    if args.output:
        from usvmission.output.plot import route_picture
        from usvmission.output.route_geojson import write_route_geojson

        out = Path(args.output)
        stem = out.with_suffix("") if out.suffix.lower() in (".geojson", ".png", ".json") else out
        write_route_geojson(model, route, stem.with_suffix(".geojson"))
        m = route.metrics
        route_picture(
            model, stem.with_suffix(".png"), [route.xy], [route.raw_xy],
            [("start", float(route.xy[0][0]), float(route.xy[0][1])), ("goal", float(route.xy[-1][0]), float(route.xy[-1][1]))],
            f"{args.method} A*: {m.distance_nmi:.2f} nmi, {m.waypoint_count} waypoints, {m.turning_times} turns",
        )
        written = [str(stem.with_suffix(".geojson")), str(stem.with_suffix(".png"))]
        written += _route_mission_files(model, route, stem, args.to)
    data: dict[str, Any] = {
        **route.metrics.as_dict(),
        "cells": model.grid.size,
        "method": args.method,
        "waypoints": [[round(lat, 8), round(lon, 8)] for lat, lon in route.waypoints_latlon],
        "turns": [t.as_dict() for t in route.turns],
        "passage": passage(model, route.xy, route.turns).as_dict(),
        "corridor": route.corridor,
        "berth_m": round(route.berth_m, 1),
        "berth_clearance_m": model.vessel.berth_clearance_m,
        "duration_s": round(duration, 1),
        "current": {"name": current.name if current is not None else None,
                    "still_water_duration_s": round(route.metrics.distance_nmi * 1852.0 / vessel.cruise_speed_mps, 1)},
        "eta_after_s": [0.0, *(round(end - times[0][0], 1) for _, end in times)],
        "tide": voyage_tide(clock, depart, span, duration, model.vessel) if clock is not None else {
            "station": None, "note": "depths as charted, at the chart's sounding datum: no tide source"},
        "timings_s": timings,
    }
    return chart, data, written


def print_tide(tide: dict[str, Any]) -> None:
    """One line on the tide a plan assumed (none: as charted)."""
    if tide.get("station"):
        print(f"tide: {tide['station']} (heights above {tide['datum']}), depart {tide['depart']}, arrive "
              f"{tide['arrive']}: every charted depth planned with {tide['tide_m_added']:+.1f} m, the lowest water "
              f"until {tide['assumed_until']} ({tide['lowest_tide_m']:+.2f} m at {tide['lowest_at']})")


def _route_mission_files(model: Any, route: Any, stem: Path, goal: tuple[float, float]) -> list[str]:
    """
    The route as a mission to fly (issue 31): NAME.plan (with a fence that keeps the land out, as ``plan`` makes
    it, and a rally point at the goal), NAME.waypoints, NAME.param and NAME.gpx; without the fence, and said,
    where no fence in the storage can keep the land out.
    """
    from dataclasses import replace

    from usvmission.cli.progress import warn
    from usvmission.errors import FenceError
    from usvmission.mission.export import own_fence, rally_items
    from usvmission.mission.files import write_mission_files
    from usvmission.mission.items import MissionParams, vehicle_parameters
    from usvmission.mission.routepoints import RoutePoint, mission_from_points

    vessel = model.vessel
    points = [RoutePoint(lat, lon, "" if k else "home", arrived_radius_m=vessel.arrived_radius_m)
              for k, (lat, lon) in enumerate(route.waypoints_latlon)]
    mission = mission_from_points(points, vessel.cruise_speed_mps)
    try:
        fence, _ = own_fence(model, mission, MissionParams())
    except FenceError as exc:
        warn(f"the mission files have no geofence: {exc}")
        fence = ()
    mission = replace(mission, fence=fence, rally=rally_items([goal]),
                      vehicle_params=vehicle_parameters(vessel, fence=bool(fence)))
    files = write_mission_files(mission, stem, ("plan", "waypoints", "gpx"), route.waypoints_latlon,
                                vessel.hazard_clearance_m)
    return [str(p) for p in files.values()]


def _print_route(args: argparse.Namespace, data: dict[str, Any], written: list[str]) -> int:
    """Print a route's answer: its JSON, or a summary, its notes and its waypoints."""
    if args.json:
        print_json(data)
        return 0
    print(f"{data['distance_nmi']:.3f} nmi, {data['waypoint_count']} waypoints, "
          f"{data['turning_times']} turns, {data['potential_hazards']} unnavigable cells beside the path (the paper's "
          "'potential hazards'; none of them is crossed)")
    for warning in data["passage"]["warnings"]:
        print(f"warning: {warning}", file=sys.stderr)
    if data["corridor"]:
        print(f"note: the {args.hex_side} grid's cells block this water, so the route follows the chart's exact "
              "corridor (no cell to blame)", file=sys.stderr)
    if data["berth_m"]:
        print(f"note: {data['berth_m']:.0f} m sailed with the {data['berth_clearance_m']:g} m berth clearance "
              "only, at the route's ends", file=sys.stderr)
    print_tide(data.get("tide") or {})
    for lat, lon in data["waypoints"]:
        print(f"  {lat:.7f}, {lon:.7f}")
    if written:
        print(f"wrote {', '.join(written)}")
    return 0


def cmd_plan(args: argparse.Namespace) -> int:
    """``usvmission plan SPEC.toml [-o DIR] [--json]``."""
    from usvmission.cli.progress import bar_callback
    from usvmission.planner import plan
    from usvmission.spec import load_spec

    spec = load_spec(args.spec)
    tide, depart = tide_args(args, spec.tide_file, spec.depart_s)
    spec = replace(spec, vessel=vessel_from_args(args, spec.vessel), areas=policy_from_args(args, spec.areas),
                   tide_file=tide, depart_s=depart, current=current_arg(args, spec.current))
    if args.hex_side:
        from usvmission.units import parse_hex_side

        try:
            spec = replace(spec, hex_side=parse_hex_side(args.hex_side))
        except ValueError as exc:
            raise InputError(f"--hex-side {args.hex_side!r}: {exc}") from None
    url = args.from_vehicle or spec.start_from_vehicle
    if url:
        from usvmission.cli.vehicle import position_from_vehicle

        lat, lon = position_from_vehicle(url)
        spec = spec.from_position(lat, lon)
        print(f"start: the vehicle's position {lat:.7f}, {lon:.7f} (read from {url})", flush=True,
              file=sys.stderr if args.json else sys.stdout)
    chart = chart_from_args(args, spec.charts)
    if spec.boats:
        return _plan_fleet(args, spec, chart)
    update, close = bar_callback()
    try:
        result = plan(spec, progress=update, chart=chart, builder=builder_from_args(args))
    finally:
        close()
    out_dir = Path(args.output) if args.output else Path("out") / spec.name
    report, missions = write_plan(result, out_dir)
    if args.json:
        print_json(report)
    else:
        print(f"order: {' > '.join(report['order'])}")
        print(f"distance {report['distance_nmi']:.2f} nmi, {report['waypoint_count']} waypoints, solver {report['solver']}"
              + (f" (paper's ACO alone: {report['aco_length']:.2f})" if report["aco_length"] is not None else ""))
        for sv in report["survey"]:
            print(f"survey {sv['name']}: {sv['lines']} lines, {sv['line_length_m'] / 1000:.2f} km of line, "
                  f"{sv['transit_m'] / 1000:.2f} km between them, coverage {sv['coverage']:.1%}, about "
                  f"{sv['duration_s'] / 3600:.2f} h")
        print(f"about {report['duration_s'] / 3600:.2f} h at {spec.vessel.cruise_speed_mps:g} m/s (holds and line turns "
              "included)")
        print_tide(report["tide"])
        if len(missions) > 1:
            print(f"note: the mission exceeds the {mission_params(spec).item_limit}-item limit: {len(missions)} missions "
                  f"({', '.join(str(len(m.items)) for m in missions)} items), each starting where the last ended",
                  file=sys.stderr)
        for warning in report["passage"]["warnings"]:
            print(f"warning: {warning}", file=sys.stderr)
        land = report["mission"]["fence_allowed_unsafe_m2"].get("LNDARE", 0.0)
        if land:
            print(f"warning: the geofence lets the boat reach {land:.0f} m^2 of charted land (LNDARE): see the "
                  "report's mission.fence_unsafe_inside", file=sys.stderr)
        if result.check is not None:
            for finding in result.check.alarms:
                print(f"warning: check found {finding.line()}", file=sys.stderr)
        for path in report["files"].values():
            print(f"wrote {path}")
    return 0


def fleet_png(fleet: Any, path: Path) -> None:
    """The fleet's picture: every boat's route over the chart, and where the nearest two are when nearest."""
    from usvmission.output.plot import fleet_picture

    near = min(fleet.parted.pairs, key=lambda p: p.distance_m, default=None)
    mark = None if near is None else (near.a_xy_m, near.b_xy_m, f"{near.a} and {near.b} {near.distance_m:.0f} m apart "
                                                                f"{near.t_s / 60:.0f} min in")
    fleet_picture(fleet.model, path, [(b.boat.name, b.route.xy) for b in fleet.boats], mark,
                  f"{fleet.spec.name}: {len(fleet.boats)} boats, makespan {fleet.makespan_s / 3600:.2f} h, "
                  f"separation {fleet.spec.separation_m:g} m")


def _plan_fleet(args: argparse.Namespace, spec: Any, chart: Any) -> int:
    """`plan` of a spec with [[boat]] tables: the split, each boat's mission files (NAME-BOAT.*) and NAME.json."""
    import json

    from usvmission.atomic import write_text
    from usvmission.cli.progress import bar_callback
    from usvmission.fleet import boat_result, plan_fleet

    update, close = bar_callback()
    try:
        fleet = plan_fleet(spec, progress=update, chart=chart, builder=builder_from_args(args))
    finally:
        close()
    out_dir = Path(args.output) if args.output else Path("out") / spec.name
    storage = mission_params(spec).fence_storage_bytes
    report: dict[str, Any] = {"name": spec.name, "fleet": fleet.report(), "timings_s": fleet.timings_s, "files": {}}
    with file_set(out_dir) as stage:
        for k, boat in enumerate(fleet.boats):
            result = boat_result(fleet, k)
            missions, fences = build_missions(result)
            for n, part in enumerate(missions, 1):
                tag = f"{boat.boat.name}" + ("" if len(missions) == 1 else f"-{n}")
                written = write_mission_files(part, stage / f"{spec.name}-{tag}", MISSION_FORMATS,
                                              result.route.waypoints_latlon if len(missions) == 1 else (),
                                              boat.boat.vessel.hazard_clearance_m, storage)
                report["files"].update({f"{fmt}-{tag}": str(out_dir / path.name) for fmt, path in written.items()})
            report["fleet"]["boats"][k]["mission"] = mission_summary(missions[0], fences)
        fleet_png(fleet, stage / f"{spec.name}.png")
        report["files"]["picture"] = str(out_dir / f"{spec.name}.png")
        write_text(stage / f"{spec.name}.json", json.dumps(report, indent=1))
    report["files"]["report"] = str(out_dir / f"{spec.name}.json")
    if args.json:
        print_json(report)
        return 0
    f = report["fleet"]
    for b in fleet.boats:
        wait = (f", waits {b.wait_s:.0f} s first" if b.wait_s else "") + (", then back to its start (else it would "
                                                                         "hold too near another boat)"
                                                                         if b.returns_to_start else "")
        print(f"boat {b.boat.name}: {len(b.tasks)} tasks, {len(b.lines)} survey lines ({b.line_length_m / 1000:.2f} km), "
              f"about {b.duration_s / 3600:.2f} h at {b.boat.vessel.cruise_speed_mps:g} m/s{wait}")
    near = f"{f['nearest_approach_m']:.0f} m" if f["nearest_approach_m"] is not None else "-"
    print(f"makespan {fleet.makespan_s / 3600:.2f} h; nearest approach of two boats {near} (separation "
          f"{spec.separation_m:g} m kept with each boat up to {spec.track_error_m:g} m off its line and "
          f"{spec.slack_s:g} s off its time); split in {fleet.split.time_s:.1f} s")
    for p in fleet.parted.conflicts:
        print(f"warning: boats {p.a} and {p.b} come {p.distance_m:.0f} m apart {p.t_s / 60:.0f} min after the start, "
              f"nearer than the separation {spec.separation_m:g} m and twice the track error {spec.track_error_m:g} m: no "
              "wait at the start parts them", file=sys.stderr)
    for b in fleet.boats:
        for finding in (b.check.alarms if b.check is not None else ()):
            print(f"warning: boat {b.boat.name}: check found {finding.line()}", file=sys.stderr)
    for path in report["files"].values():
        print(f"wrote {path}")
    return 0


#: What a plan writes of each mission (and its .param beside them), for `plan` and `survey` alike.
MISSION_FORMATS = ("plan", "waypoints", "gpx", "rtz")


def write_plan(result: Any, out_dir: Path) -> tuple[dict[str, Any], tuple[Any, ...]]:
    """
    Write a plan's whole set of files into ``out_dir`` (replacing the old set, or nothing): its missions (split
    over the item limit) in :data:`MISSION_FORMATS` and the report (NAME.json), GeoJSON and pictures; return the
    report and the missions.
    """
    import json

    from usvmission.atomic import write_text
    from usvmission.mission.formats.geojson import mission_features
    from usvmission.output.report import plan_report, write_plan_outputs

    spec = result.spec
    missions, fences = build_missions(result)
    storage = mission_params(spec).fence_storage_bytes
    with file_set(out_dir) as stage:  # the whole set replaces the old one, or none of it does
        staged = write_plan_outputs(result, stage, [f for m in missions for f in mission_features(m)])
        for k, part in enumerate(missions, 1):
            tag = "" if len(missions) == 1 else f"-{k}"
            staged.update({f"{fmt}{tag}": path for fmt, path in
                           write_mission_files(part, stage / f"{spec.name}{tag}", MISSION_FORMATS,
                                               result.route.waypoints_latlon if len(missions) == 1 else (),
                                               spec.vessel.hazard_clearance_m, storage).items()})
        report = plan_report(result)
        report["mission"] = mission_summary(missions[0], fences) | fence_report(result, missions[0], fences)
        report["missions"] = [mission_summary(m, fences) for m in missions]
        report["files"] = {k: str(out_dir / p.name) for k, p in staged.items()}
        write_text(staged["report"], json.dumps(report, indent=1))  # the report with what was written
    return report, missions


def cmd_export(args: argparse.Namespace) -> int:
    """``usvmission export SPEC.toml|NAME.plan|NAME.waypoints|NAME.gpx|NAME.rtz --format F -o OUT``."""
    track: list[tuple[float, float]] = []
    xtd_m = None
    if Path(args.source).suffix.lower() == ".toml":  # planned here: the GPX gets the path as a track too
        from usvmission.planner import plan
        from usvmission.spec import load_spec

        result = plan(load_spec(args.source))
        mission = build_mission(result)[0]
        track = result.route.waypoints_latlon
        xtd_m = result.spec.vessel.hazard_clearance_m
    else:
        mission = read_mission_file(args.source)
    out = Path(args.output)
    files = write_mission_files(mission, out.with_suffix(""), (args.format,), track, xtd_m)
    held = {"plan": f"{len(mission.items)} mission, {len(mission.fence)} fence, {len(mission.rally)} rally items",
            "waypoints": f"{len(mission.items)} mission items (a .waypoints file holds no fence or rally)",
            "geojson": f"{len(mission.items)} mission, {len(mission.fence)} fence, {len(mission.rally)} rally items",
            "gpx": f"a route of {len(mission.waypoints()) + 1} points" + (f" and a track of {len(track)}" if track else ""),
            "rtz": f"an RTZ 1.0 route of {len(mission.waypoints()) + 1} waypoints"}
    for kind, path in files.items():
        what = held.get(kind, f"{len(mission.vehicle_params)} vehicle parameters")
        print(f"wrote {path} ({what})")
    return 0


def cmd_tour(args: argparse.Namespace) -> int:
    """``usvmission tour --matrix FILE.csv``."""
    from usvmission.tour.solve import TourParams, read_matrix_csv, solve_tour

    names, d = read_matrix_csv(args.matrix)
    for label, value in (("start", args.start), ("goal", args.goal)):
        if value and value not in names:
            raise UsvMissionError(f"{label} {value!r} is not a point of the matrix ({', '.join(names)})")
    start = names.index(args.start) if args.start else 0
    goal = names.index(args.goal) if args.goal else len(names) - 1
    tour = solve_tour(d, start, goal, TourParams(solver=args.solver), args.seed)
    data: dict[str, Any] = {"order": tour.names(names), "length": tour.length, "solver": tour.solver, "time_s": tour.time_s}
    if args.json:
        print_json(data)
    else:
        print(" > ".join(data["order"]), f"  length {tour.length:.4f} ({tour.solver}, {tour.time_s * 1e3:.1f} ms)")
    return 0


def add_commands(sub: Any) -> None:
    """Register the planning subcommands."""
    route = sub.add_parser("route", help="plan a safe, smoothed path between two points")
    route.add_argument("charts", nargs="+", metavar="CHART", help="chart files or folders")
    route.add_argument("--from", dest="from_", action=LatLon, required=True, metavar="LAT,LON", help="start, decimal degrees (negative: south/west)")
    route.add_argument("--to", action=LatLon, required=True, metavar="LAT,LON", help="goal, decimal degrees")
    add_vessel_args(route)
    add_tide_options(route)
    route.add_argument("--bbox", type=bbox, default=None,
                       help="W,S,E,N in lon/lat to grid (default: the two points' box, grown until a path is found)")
    route.add_argument("--method", choices=["guided", "improved", "hex", "square4", "square8", "dijkstra"], default="guided",
                       help="guided (default: h = D with the paper's guidance value as tie-breaker), improved (the paper's h = D p), "
                            "hex (plain A*, h = D), square4 and square8 (A* on square grids, for comparison), dijkstra "
                            "(no heuristic)")
    route.add_argument("--no-smooth", action="store_true", help="return the raw cell path (no smoothing or turns)")
    route.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    route.add_argument("-o", "--output", metavar="OUT", help="write OUT.geojson and OUT.png (the route over the chart)")
    route.set_defaults(handler=cmd_route)

    plan = sub.add_parser("plan", help="plan a whole mission spec and write its files")
    plan.add_argument("spec", help="mission spec (TOML), e.g. missions/paper.toml")
    plan.add_argument("-o", "--output", help="output folder (default: out/NAME in the current folder); the files "
                                             "replace the previous set there together")
    plan.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    plan.add_argument("--from-vehicle", metavar="URL", help="start from the vehicle's current position, read over this "
                                                            "connection (as [start] from_vehicle = \"URL\" in the spec)")
    add_chart_options(plan)
    add_vessel_options(plan, spec=True)
    add_tide_options(plan)
    plan.add_argument("--hex-side", default=None, help='hex side, "50 m" or "0.002 deg" (default: the spec\'s [grid] '
                                                       'hex_side, else 50 m)')
    plan.set_defaults(handler=cmd_plan)

    export = sub.add_parser("export", help="convert a spec or mission file to .plan, .waypoints, .geojson, .gpx or .rtz")
    export.add_argument("source", help="SPEC.toml (planned first), NAME.plan, NAME.waypoints, NAME.gpx or NAME.rtz")
    export.add_argument("--format", choices=["plan", "waypoints", "geojson", "gpx", "rtz"], required=True,
                        help="plan (QGroundControl), waypoints (WPL 110), geojson, gpx (GPX 1.1 route, plus the "
                             "planned path as a track from a spec), rtz (RTZ 1.0 for ECDIS); plan and waypoints also "
                             "write NAME.param")
    export.add_argument("-o", "--output", required=True, metavar="OUT", help="output file (its suffix follows --format)")
    export.set_defaults(handler=cmd_export)

    tour = sub.add_parser("tour", help="order points given only a cost matrix (CSV)")
    tour.add_argument("--matrix", required=True, metavar="CSV", help=MATRIX_FORMAT)
    tour.add_argument("--start", metavar="NAME", help="the start point (default: the first)")
    tour.add_argument("--goal", metavar="NAME", help="the goal point (default: the last)")
    tour.add_argument("--solver", choices=["auto", "exact", "aco"], default="auto", help=f"auto (default: exact up to {AUTO_EXACT_MAX_TASKS} task points, else ACO with local search), exact (Held-Karp, at most {MAX_EXACT_TASKS} task points), aco (the paper's colony)")
    tour.add_argument("--seed", type=int, default=0, help="random seed of the colony (default 0)")
    tour.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    tour.set_defaults(handler=cmd_tour)
