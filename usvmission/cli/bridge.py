"""Command-line handler of ``bridge``: own the vehicle's link and share it with every ground station."""

from __future__ import annotations

import argparse
import sys
import threading
from typing import Any

from usvmission.cli.common import (
    add_vessel_options,
    chart_from_args,
    policy_from_args,
    vessel_from_args,
)
from usvmission.errors import InputError


def _watch(args: argparse.Namespace) -> Any:
    """The bridge's safety watch from --chart and --plan, or None."""
    checks = []
    if args.chart:
        from usvmission.charts.watch import DangerWatch

        checks.append(DangerWatch(chart_from_args(args, args.chart), vessel_from_args(args), policy_from_args(args)).short)
    if args.plan:
        from usvmission.charts.watch import CorridorWatch
        from usvmission.mission.files import read_mission_file

        mission = read_mission_file(args.plan)
        points = [(it.lat_deg, it.lon_deg) for it in mission.waypoints()]
        checks.append(CorridorWatch([(mission.home_lat_deg, mission.home_lon_deg), *points], args.corridor_m))
    if not checks:
        return None

    def watch(lat: float, lon: float) -> str | None:
        for check in checks:
            note = check(lat, lon)
            if note:
                return str(note)
        return None

    return watch


def nmea_route(plan_path: str) -> list[tuple[str, float, float]]:
    """The route of a mission file for NMEA's WPL and RTE: ``(name, lat, lon)``, home first, named as the
    GPX export names it."""
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.routepoints import route_points

    return [(p.name, p.lat_deg, p.lon_deg) for p in route_points(read_mission_file(plan_path))]


def cmd_bridge(args: argparse.Namespace) -> int:
    """``usvmission bridge --connect URL --out URL [--out URL ...]``."""
    from usvmission.cli.progress import warn
    from usvmission.vehicle.router import Router

    nmea = None
    if not args.nmea_rate_hz > 0:
        raise InputError(f"--nmea-rate-hz {args.nmea_rate_hz:g}: must be more than 0 sentences a second (OpenCPN "
                         "expects 1-2)")
    if args.nmea_out:
        from usvmission.vehicle.nmea import NmeaFeed

        nmea = NmeaFeed(nmea_route(args.plan) if args.plan else [], rate_hz=args.nmea_rate_hz)
    router = Router(args.connect, args.out or [], None if args.no_local else args.local, watch=_watch(args), notify=warn,
                    nmea_out=args.nmea_out, nmea=nmea)
    local = "" if args.no_local else f"; usvmission commands: --connect {args.local.replace('udpin:', 'udpout:', 1)}"
    print(f"bridge: vehicle {args.connect} <-> {', '.join(args.out or []) or 'no GCS'}{local}; Ctrl-C stops", flush=True)
    stop = threading.Event()
    show = args.stats_s > 0 and (sys.stderr.isatty() or args.stats)
    try:
        router.run(stop.is_set, stats=(lambda line: print(line, file=sys.stderr, flush=True)) if show else None,
                   stats_every_s=args.stats_s or 5.0)
    except KeyboardInterrupt:
        pass
    finally:
        router.close()
        print(f"stopped: {router.stats_line()}", flush=True)
    return 0


def add_commands(sub: Any) -> None:
    """Register the bridge subcommand."""
    from usvmission.vehicle.router import DEFAULT_LOCAL

    br = sub.add_parser("bridge", help="own the vehicle link and share it with QGroundControl and usvmission")
    br.add_argument("--connect", required=True, help="the vehicle: /dev/ttyUSB0,57600, udpin:0.0.0.0:14550, tcp:HOST:PORT")
    br.add_argument("--out", action="append", metavar="URL",
                    help="a ground station (repeatable): udpout:127.0.0.1:14550 for QGC here, udpin:HOST:PORT, tcpin:HOST:PORT")
    br.add_argument("--local", default=DEFAULT_LOCAL,
                    help=f"where usvmission's own commands connect (default {DEFAULT_LOCAL}; they use udpout:...)")
    br.add_argument("--no-local", action="store_true", help="no endpoint for usvmission's own commands")
    br.add_argument("--chart", nargs="+", help="chart(s): warn every GCS when the vehicle nears a charted danger")
    br.add_argument("--plan", help="a .plan/.waypoints: warn every GCS when the vehicle leaves its corridor")
    br.add_argument("--nmea-out", metavar="udpout:HOST:PORT",
                    help="also send NMEA 0183 (RMC, GGA, VTG, HDT; with --plan the route as WPL/RTE) from the vehicle's "
                         "telemetry to a chart plotter: OpenCPN listens on udpout:127.0.0.1:10110")
    br.add_argument("--nmea-rate-hz", type=float, default=1.0, help="NMEA position sentences per second (default 1)")
    br.add_argument("--corridor-m", type=float, default=100.0, help="corridor half-width in metres (default 100)")
    add_vessel_options(br)
    br.add_argument("--stats-s", type=float, default=5.0, help="seconds between statistics lines on a terminal (default 5; 0: none)")
    br.add_argument("--stats", action="store_true", help="print statistics even when not on a terminal")
    br.set_defaults(handler=cmd_bridge)
