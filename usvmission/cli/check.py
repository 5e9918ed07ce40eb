"""Command-line handler for ``usvmission check``: any route against the chart, with alarms and warnings."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from usvmission.cli.common import (
    add_chart_options,
    add_tide_options,
    add_vessel_options,
    chart_from_args,
    current_arg,
    plural,
    policy_from_args,
    print_json,
    tide_args,
    vessel_from_args,
)
from usvmission.errors import UsvMissionError

#: Exit status of a route with alarms (1 stays for errors).
ALARM_EXIT = 4


def cmd_check(args: argparse.Namespace) -> int:
    """``usvmission check ROUTE CHART... [--json] [-o REPORT]``."""
    from usvmission.atomic import write_text
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.geometry import sailed_points
    from usvmission.routing.check import check_route

    mission = read_mission_file(args.route)
    points, legs, notes = sailed_points(mission, args.item_limit)
    if len(points) < 2:
        raise UsvMissionError(f"{args.route}: the route has {len(points)} position(s); a route needs at least two")
    if not args.charts:
        if not args.ais:
            raise UsvMissionError("check needs CHART... (the charts to judge the route on), or --ais FILE alone to "
                                  "judge it against recorded traffic only")
        return _traffic_only(args, mission, points, legs)
    chart = chart_from_args(args, print_notes=False)  # the notes are the report's warnings, printed below
    vessel = vessel_from_args(args)
    sailed = None if args.polyline_only else sail_params(mission, vessel)
    clock = tide_from_args(args, chart)
    current = current_arg(args)
    tidal = None
    if clock is not None:
        from usvmission.routing.tidal import TidalJudge
        from usvmission.tide.source import parse_time_s

        judge = TidalJudge(chart, vessel, points, clock, legs, policy_from_args(args), [*notes, *chart.notes], sailed,
                           holds_of(mission), current)
        tidal = judge.judge(parse_time_s(args.depart, "--depart"))
        report = tidal.check
    else:
        report = check_route(chart, vessel, points, legs, policy_from_args(args), notes=[*notes, *chart.notes],
                             sailed=sailed)
    data: dict[str, Any] = {"route": str(args.route), **report.as_dict(), "tide": tide_summary(tidal, chart),
                            "voyage": voyage_summary(points, legs, mission, vessel, current, args)}
    traffic = traffic_of(args, mission, points, legs, vessel, current)
    if traffic is not None:
        data["ais"] = traffic.as_dict()
    if args.output:
        stem = Path(args.output)
        stem = stem.with_suffix("") if stem.suffix.lower() in (".json", ".png") else stem
        from usvmission.output.plot import check_picture

        write_text(stem.with_suffix(".json"), json.dumps(data, indent=1))
        check_picture(report, stem.with_suffix(".png"), f"{Path(args.route).name}: {plural(len(report.alarms), 'alarm')}, "
                      f"{plural(len(report.warnings), 'warning')}", chart, vessel)
        data["files"] = [str(stem.with_suffix(".json")), str(stem.with_suffix(".png"))]
    if args.json:
        print_json(data)
    else:
        verdict = "no alarms" if not report.alarms else plural(len(report.alarms), "alarm")
        print(f"{args.route}: {plural(report.legs, 'leg')}, {report.length_m / 1852:.2f} nmi: {verdict}, "
              f"{plural(len(report.warnings), 'warning')}")
        for k, f in enumerate(report.findings, 1):
            print(f"  {k:3d} {f.line()}")
        print(f"  tide: {tide_line(tidal, chart)}")
        if traffic is not None:
            print_traffic(traffic, args.ais)
        for path in data.get("files", []):
            print(f"wrote {path}")
    return ALARM_EXIT if report.alarms else 0


def traffic_of(args: argparse.Namespace, mission: Any, points: Any, legs: Any, vessel: Any, current: Any) -> Any:
    """The route against the recording of ``--ais FILE`` at the planned times (None without it)."""
    if not getattr(args, "ais", None):
        return None
    from usvmission.tide.current import sail_times_s
    from usvmission.tide.source import parse_time_s
    from usvmission.traffic.aivdm import read_ais_file
    from usvmission.traffic.check import check_traffic

    if not args.cpa_m > 0 or not args.tcpa_s > 0:
        raise UsvMissionError(f"--cpa-m {args.cpa_m:g} and --tcpa-s {args.tcpa_s:g} must both be more than 0")
    rec = read_ais_file(args.ais)
    if args.depart:
        depart = parse_time_s(args.depart, "--depart")
    else:
        times = [r.t_s for r in rec.reports if r.t_s is not None]
        depart = min(times) if times else 0.0
    speed = mission.cruise_speed_mps or vessel.cruise_speed_mps
    track, when = [], []
    for (a, b), (t0, t1) in zip(zip(points[:-1], points[1:]), sail_times_s(points, depart, speed, current,
                                                                              holds_of(mission), legs)):
        track += [a, b]
        when += [t0, t1]
    report = check_traffic(track, when, rec.reports, rec.statics, args.cpa_m, args.tcpa_s)
    extra = []
    if not args.depart and report.timed:
        extra.append("no --depart: the boat is taken to leave when the recording begins")
    for what, n in (("empty", rec.empty), ("incomplete multi-sentence", rec.incomplete)):
        if n:
            extra.append(f"{n} {what} AIS messages in the recording carried nothing to decode")
    from dataclasses import replace

    return replace(report, notes=(*report.notes, *extra))


def print_traffic(traffic: Any, path: str) -> None:
    """The traffic part of ``check``'s lines."""
    from usvmission.units import iso_utc

    span = (f", recorded {iso_utc(traffic.recorded_from_s)} .. {iso_utc(traffic.recorded_to_s)}"
            if traffic.recorded_from_s is not None else "")
    print(f"  ais: {plural(traffic.targets, 'ship')} in {path}{span}; {plural(len(traffic.lanes), 'lane crossing')}, "
          f"{plural(len(traffic.close), 'ship')} within {traffic.cpa_m:g} m at the planned times")
    for c in traffic.lanes:
        ships = ", ".join(c.ships[:3]) + (f" +{len(c.ships) - 3}" if len(c.ships) > 3 else "")
        print(f"      crosses the track of {ships} at {c.lat_deg:.5f}, {c.lon_deg:.5f} ({c.along_m / 1852:.2f} nmi along)")
    for e in traffic.close:
        print(f"      {e.label}: CPA {e.cpa_m:.0f} m at {iso_utc(e.at_s) if traffic.timed else f'+{e.tcpa_s:.0f} s'}, "
              f"near {e.lat_deg:.5f}, {e.lon_deg:.5f}")
    for note in traffic.notes:
        print(f"      note: {note}")


def _traffic_only(args: argparse.Namespace, mission: Any, points: Any, legs: Any) -> int:
    """``check ROUTE --ais FILE`` without charts: the route against recorded traffic alone."""
    vessel = vessel_from_args(args)
    traffic = traffic_of(args, mission, points, legs, vessel, current_arg(args))
    data = {"route": str(args.route), "charts": [], "ais": traffic.as_dict()}
    if args.output:
        from usvmission.atomic import write_text

        stem = Path(args.output)
        stem = stem.with_suffix("") if stem.suffix.lower() in (".json", ".png") else stem
        write_text(stem.with_suffix(".json"), json.dumps(data, indent=1))
        data["files"] = [str(stem.with_suffix(".json"))]
    if args.json:
        print_json(data)
    else:
        print(f"{args.route}: no chart given, judged against recorded traffic only")
        print_traffic(traffic, args.ais)
        for path in data.get("files", []):
            print(f"wrote {path}")
    return 0


def tide_from_args(args: argparse.Namespace, chart: Any) -> Any:
    """The tide clock of ``--tide FILE`` on the chart's sounding datum (None without it); ``--depart`` goes with it."""
    if hasattr(args, "depart"):
        tide_args(args)
    if getattr(args, "tide", None) is None:
        return None
    from usvmission.tide.clock import chart_clock
    from usvmission.tide.source import read_tide

    return chart_clock(read_tide(args.tide), chart.cells)


def tide_summary(tidal: Any, chart: Any) -> dict[str, Any]:
    """The report's ``tide``: the tide each leg was judged at, or, without a tide, that depths are as charted."""
    if tidal is not None:
        return dict(tidal.as_dict())
    datums = sorted({c.sounding_datum for c in chart.cells if c.sounding_datum})
    from usvmission.tide.datum import datum_name

    return {"station": None, "note": "depths as charted, at the sounding datum (" +
            (", ".join(datum_name(d) for d in datums) or "not given") + "): no tide source"}


def tide_line(tidal: Any, chart: Any) -> str:
    """One line on the tide used."""
    summary = tide_summary(tidal, chart)
    if tidal is None:
        return str(summary["note"])
    least = summary["least_under_keel_m"]
    ukc = (f"; least under-keel clearance {least['ukc_m']:.2f} m on leg {least['leg']} at {least['at']} (charted "
           f"{least['charted_depth_m']:g} m + tide {least['tide_m']:+.2f} m)") if least else ""
    return (f"{summary['station']}, heights above {summary['datum']}, depart {summary['depart']}, arrive "
            f"{summary['arrive']}{ukc}")


def voyage_summary(points: Any, legs: Any, mission: Any, vessel: Any, current: Any, args: argparse.Namespace) -> dict[str, Any]:
    """The voyage's time at the mission's speed, over the ground in the current (and through still water)."""
    from usvmission.tide.current import sail_times_s
    from usvmission.tide.source import parse_time_s

    speed = mission.cruise_speed_mps or vessel.cruise_speed_mps
    depart = parse_time_s(args.depart, "--depart") if getattr(args, "depart", None) else 0.0
    holds = holds_of(mission)
    still = sail_times_s(points, 0.0, speed, None, holds, legs)
    moving = sail_times_s(points, depart, speed, current, holds, legs) if current is not None else None
    return {"current": current.name if current is not None else None, "speed_mps": speed,
            "still_water_duration_s": round(still[-1][1], 1),
            "duration_s": round(moving[-1][1] - depart, 1) if moving else round(still[-1][1], 1)}


def holds_of(mission: Any) -> dict[int, float]:
    """Each waypoint's hold (s) by item, for the clock of a voyage."""
    return {it.seq: float(it.param1) for it in mission.waypoints() if it.param1 > 0}


def cmd_window(args: argparse.Namespace) -> int:
    """``usvmission window ROUTE CHART... --tide FILE --from TIME --to TIME``: when the route may be sailed."""
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.geometry import sailed_points
    from usvmission.routing.tidal import TidalJudge, spans
    from usvmission.tide.source import parse_time_s
    from usvmission.units import iso_utc

    mission = read_mission_file(args.route)
    points, legs, notes = sailed_points(mission)
    if len(points) < 2:
        raise UsvMissionError(f"{args.route}: the route has {len(points)} position(s); a route needs at least two")
    t0, t1 = parse_time_s(args.from_, "--from"), parse_time_s(args.to, "--to")
    if not (t1 >= t0) or not (args.step_min > 0):
        raise UsvMissionError(f"--to must not be before --from, and --step-min must be > 0 (got {args.step_min:g})")
    chart = chart_from_args(args, print_notes=False)
    vessel = vessel_from_args(args)
    clock = tide_from_args(args, chart)
    judge = TidalJudge(chart, vessel, points, clock, legs, policy_from_args(args), [*notes, *chart.notes],
                       None if args.polyline_only else sail_params(mission, vessel), holds_of(mission),
                       current_arg(args))
    from usvmission.cli.progress import bar_callback

    update, close = bar_callback()
    try:
        found = judge.window(t0, t1, args.step_min * 60.0, update)
    finally:
        close()
    runs = spans(found)
    data = {"route": str(args.route), "station": clock.name, "datum": clock.datum, "from": iso_utc(t0), "to": iso_utc(t1),
            "step_min": args.step_min, "departures": len(found), "safe_departures": sum(ok for _, ok in found),
            "windows": [{"first": iso_utc(a), "last": iso_utc(b)} for a, b in runs]}
    if args.json:
        print_json(data)
    else:
        print(f"{args.route}: {data['safe_departures']} of {len(found)} departures every {args.step_min:g} min from "
              f"{data['from']} to {data['to']} free of alarms (tide at {clock.name}, above {clock.datum})")
        for a, b in runs:
            print(f"  depart {iso_utc(a)} .. {iso_utc(b)}")
        if not runs:
            print("  no departure in the span: the route needs more water than the tide gives, or has alarms at any tide")
    return 0 if runs else ALARM_EXIT


def sail_params_of(vessel: Any) -> Any:
    """How the vessel flies its waypoints: its cruise speed, turn radius and arrived radius."""
    from usvmission.routing.sailed import SailParams

    return SailParams(vessel.cruise_speed_mps, vessel.min_turn_radius_m, vessel.arrived_radius_m)


def sail_params(mission: Any, vessel: Any) -> Any:
    """How the vehicle will fly ``mission``: its cruise speed (else the vessel's), the largest arrived radius its
    waypoints set (else the vessel's) and the vessel's turn radius."""
    from usvmission.routing.sailed import SailParams

    radii = [float(it.param2) for it in mission.waypoints() if it.param2 > 0]
    return SailParams(mission.cruise_speed_mps or vessel.cruise_speed_mps, vessel.min_turn_radius_m,
                      max(radii) if radii else vessel.arrived_radius_m)


def add_ais_options(p: argparse.ArgumentParser) -> None:
    """--ais FILE, --cpa-m, --tcpa-s."""
    from usvmission.traffic.check import CPA_M, TCPA_S

    p.add_argument("--ais", metavar="FILE", default=None,
                   help="a recorded AIVDM log: the traffic lanes the route crosses and the ships that would pass within "
                        "--cpa-m at the planned times (from --depart, else when the recording begins)")
    p.add_argument("--cpa-m", type=float, default=CPA_M, help=f"closest point of approach to warn at (default {CPA_M:g} m)")
    p.add_argument("--tcpa-s", type=float, default=TCPA_S,
                   help=f"how far ahead a ship's course and speed are trusted (default {TCPA_S:g} s)")


def add_commands(sub: Any) -> None:
    """Register ``check``."""
    p = sub.add_parser("check", help="check any route (.plan, .waypoints, .gpx, .rtz or a spec) against the chart: "
                                     "exit 0 safe, 4 with alarms")
    p.add_argument("route", help="ROUTE: NAME.plan, NAME.waypoints, NAME.gpx, NAME.rtz or SPEC.toml (planned first)")
    p.add_argument("charts", nargs="*", metavar="CHART", help="chart files, folders or exchange sets (none: with --ais, "
                                                              "traffic only)")
    p.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
    add_ais_options(p)
    p.add_argument("-o", "--output", metavar="REPORT", help="write REPORT.json and REPORT.png (alarms numbered)")
    p.add_argument("--item-limit", type=int, default=655,
                   help="mission items the vehicle holds; more is a warning (default 655, ArduPilot Rover)")
    p.add_argument("--polyline-only", action="store_true",
                   help="judge the straight legs only, not also each turn as the boat sails it (at --min-turn-radius-m, "
                        "from the arrived radius and from the waypoint)")
    add_tide_options(p)
    add_chart_options(p)
    add_vessel_options(p)
    p.set_defaults(handler=cmd_check)
    w = sub.add_parser("window", help="the departure times a route may be sailed at, by the tide: exit 0 with a "
                                      "window, 4 with none")
    w.add_argument("route", help="ROUTE: NAME.plan, NAME.waypoints, NAME.gpx, NAME.rtz")
    w.add_argument("charts", nargs="+", metavar="CHART", help="chart files, folders or exchange sets")
    w.add_argument("--tide", metavar="FILE", required=True,
                   help="a tide station's harmonics (JSON, as neaps/tide-database holds NOAA's) or a CSV of time, "
                        "height_m, datum")
    w.add_argument("--from", dest="from_", metavar="TIME", required=True,
                   help="first departure time, ISO 8601 with its zone (e.g. 2026-12-21T00:00Z)")
    w.add_argument("--to", metavar="TIME", required=True, help="last departure time, ISO 8601 with its zone")
    w.add_argument("--step-min", type=float, default=10.0, help="minutes between the departures tried (default 10)")
    w.add_argument("--polyline-only", action="store_true", help="judge the straight legs only, not the turns as sailed")
    w.add_argument("--current", metavar="SPEED@TOWARD|FILE", default=None,
                   help="the water's motion: SPEED_MPS@TOWARD_DEG or a CSV of lat, lon, speed_mps, toward_deg (and time)")
    w.add_argument("--json", action="store_true", help="print the windows as JSON on stdout")
    add_chart_options(w)
    add_vessel_options(w)
    w.set_defaults(handler=cmd_window)
