"""Command-line handler for ``usvmission check``: any route against the chart, with alarms and warnings."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from usvmission.cli.common import (
    add_chart_options,
    add_vessel_options,
    chart_from_args,
    plural,
    policy_from_args,
    print_json,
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
    chart = chart_from_args(args, print_notes=False)  # the notes are the report's warnings, printed below
    vessel = vessel_from_args(args)
    sailed = None if args.polyline_only else sail_params(mission, vessel)
    report = check_route(chart, vessel, points, legs, policy_from_args(args), notes=[*notes, *chart.notes],
                         sailed=sailed)
    data: dict[str, Any] = {"route": str(args.route), **report.as_dict()}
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
        for path in data.get("files", []):
            print(f"wrote {path}")
    return ALARM_EXIT if report.alarms else 0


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


def add_commands(sub: Any) -> None:
    """Register ``check``."""
    p = sub.add_parser("check", help="check any route (.plan, .waypoints, .gpx, .rtz or a spec) against the chart: "
                                     "exit 0 safe, 4 with alarms")
    p.add_argument("route", help="ROUTE: NAME.plan, NAME.waypoints, NAME.gpx, NAME.rtz or SPEC.toml (planned first)")
    p.add_argument("charts", nargs="+", metavar="CHART", help="chart files, folders or exchange sets")
    p.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
    p.add_argument("-o", "--output", metavar="REPORT", help="write REPORT.json and REPORT.png (alarms numbered)")
    p.add_argument("--item-limit", type=int, default=655,
                   help="mission items the vehicle holds; more is a warning (default 655, ArduPilot Rover)")
    p.add_argument("--polyline-only", action="store_true",
                   help="judge the straight legs only, not also each turn as the boat sails it (at --min-turn-radius-m, "
                        "from the arrived radius and from the waypoint)")
    add_chart_options(p)
    add_vessel_options(p)
    p.set_defaults(handler=cmd_check)
