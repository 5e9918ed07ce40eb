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


def plans_by_sysid(specs: list[str] | None) -> dict[int | None, str]:
    """``--plan [SYSID:]FILE`` (repeatable): each vehicle's plan by its system id, None for every vehicle."""
    plans: dict[int | None, str] = {}
    for text in specs or []:
        head, sep, rest = text.partition(":")
        sysid = int(head) if sep and head.isdigit() else None
        path = rest if sysid is not None else text
        if sysid is not None and not 1 <= sysid <= 255:
            raise InputError(f"--plan {text!r}: the system id must be 1 to 255")
        if sysid in plans:
            raise InputError(f"--plan {text!r}: {'vehicle ' + str(sysid) if sysid else 'every vehicle'} has a plan "
                             f"already ({plans[sysid]})")
        plans[sysid] = path
    return plans


def _corridor(path: str, corridor_m: float) -> Any:
    """The corridor watch of one plan."""
    from usvmission.charts.watch import CorridorWatch
    from usvmission.mission.files import read_mission_file

    mission = read_mission_file(path)
    points = [(it.lat_deg, it.lon_deg) for it in mission.waypoints()]
    return CorridorWatch([(mission.home_lat_deg, mission.home_lon_deg), *points], corridor_m)


def _watch(args: argparse.Namespace, plans: dict[int | None, str]) -> Any:
    """The bridge's safety watch for every vehicle from --chart and a --plan without a system id, or None."""
    checks = []
    if args.chart:
        from usvmission.charts.watch import DangerWatch

        checks.append(DangerWatch(chart_from_args(args, args.chart), vessel_from_args(args), policy_from_args(args)).short)
    if plans.get(None):
        checks.append(_corridor(plans[None], args.corridor_m))
    if not checks:
        return None

    def watch(lat: float, lon: float) -> str | None:
        for check in checks:
            note = check(lat, lon)
            if note:
                return str(note)
        return None

    return watch


def _traffic(args: argparse.Namespace) -> tuple[Any, Any]:
    """The AIS watch and feed of ``--ais URL`` (None, None without it)."""
    if not args.ais:
        return None, None
    if not args.cpa_m > 0 or not args.tcpa_s > 0 or not args.ais_stale_s > 0:
        raise InputError(f"--cpa-m {args.cpa_m:g}, --tcpa-s {args.tcpa_s:g} and --ais-stale-s {args.ais_stale_s:g} must "
                         "all be more than 0")
    from usvmission.traffic.aivdm import AivdmDecoder
    from usvmission.traffic.feed import AisFeed
    from usvmission.traffic.live import AisWatch

    decoder = AivdmDecoder()
    return AisWatch(decoder.feed, args.cpa_m, args.tcpa_s, args.ais_stale_s), AisFeed(args.ais)


def _route(plan: str | None) -> list[tuple[int, float, float]]:
    """The plan's waypoints as ``(seq, lat, lon)``, for the CPA along the route still to sail."""
    if not plan:
        return []
    from usvmission.mission.files import read_mission_file

    return [(it.seq, it.lat_deg, it.lon_deg) for it in read_mission_file(plan).waypoints()]


def nmea_route(plan_path: str) -> list[tuple[str, float, float]]:
    """The route of a mission file for NMEA's WPL and RTE: ``(name, lat, lon)``, home first, named as the
    GPX export names it."""
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.routepoints import route_points

    return [(p.name, p.lat_deg, p.lon_deg) for p in route_points(read_mission_file(plan_path))]


def cmd_bridge(args: argparse.Namespace) -> int:
    """``usvmission bridge --connect URL [--connect URL ...] --out URL [--out URL ...]``."""
    from usvmission.cli.progress import warn
    from usvmission.vehicle.router import Router

    nmea = None
    if not args.nmea_rate_hz > 0:
        raise InputError(f"--nmea-rate-hz {args.nmea_rate_hz:g}: must be more than 0 sentences a second (OpenCPN "
                         "expects 1-2)")
    plans = plans_by_sysid(args.plan)
    followed = args.nmea_sysid
    if args.nmea_out:
        from usvmission.vehicle.nmea import NmeaFeed

        shown = plans.get(followed) or plans.get(None)  # the route of the vehicle the NMEA output follows
        nmea = NmeaFeed(nmea_route(shown) if shown else [], rate_hz=args.nmea_rate_hz)
    ais, feed = _traffic(args)
    own = {k: v for k, v in plans.items() if k is not None}
    router = Router(args.connect, args.out or [], None if args.no_local else args.local, watch=_watch(args, plans),
                    notify=warn, nmea_out=args.nmea_out, nmea=nmea, ais=ais, ais_feed=feed, route=_route(plans.get(None)),
                    watches={k: _corridor(v, args.corridor_m) for k, v in own.items()},
                    routes={k: _route(v) for k, v in own.items()}, nmea_sysid=followed)
    local = "" if args.no_local else f"; usvmission commands: --connect {args.local.replace('udpin:', 'udpout:', 1)}"
    print(f"bridge: vehicle {', '.join(args.connect)} <-> {', '.join(args.out or []) or 'no GCS'}{local}; Ctrl-C stops",
          flush=True)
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
    br.add_argument("--connect", required=True, action="append", metavar="URL",
                    help="the vehicle link: /dev/ttyUSB0,57600, udpin:0.0.0.0:14550, tcp:HOST:PORT; several vehicles may "
                         "share one link (each its own SYSID_THISMAV), and --connect again adds a link")
    br.add_argument("--out", action="append", metavar="URL",
                    help="a ground station (repeatable): udpout:127.0.0.1:14550 for QGC here, udpin:HOST:PORT, tcpin:HOST:PORT")
    br.add_argument("--local", default=DEFAULT_LOCAL,
                    help=f"where usvmission's own commands connect (default {DEFAULT_LOCAL}; they use udpout:...)")
    br.add_argument("--no-local", action="store_true", help="no endpoint for usvmission's own commands")
    br.add_argument("--chart", nargs="+", help="chart(s): warn every GCS when the vehicle nears a charted danger")
    br.add_argument("--plan", action="append", metavar="[SYSID:]FILE",
                    help="a .plan/.waypoints: warn every GCS when the vehicle leaves its corridor; SYSID: for one "
                         "vehicle of several (repeatable, one a vehicle); none: every vehicle")
    br.add_argument("--nmea-out", metavar="udpout:HOST:PORT",
                    help="also send NMEA 0183 (RMC, GGA, VTG, HDT; with --plan the route as WPL/RTE) from the vehicle's "
                         "telemetry to a chart plotter: OpenCPN listens on udpout:127.0.0.1:10110")
    br.add_argument("--nmea-rate-hz", type=float, default=1.0, help="NMEA position sentences per second (default 1)")
    br.add_argument("--nmea-sysid", type=int, default=None, choices=range(1, 256), metavar="N",
                    help="the vehicle the NMEA output follows, by its system id (default: the first one heard)")
    br.add_argument("--ais", metavar="SOURCE",
                    help="an AIS receiver or feed (udp:PORT, tcp:HOST:PORT, /dev/ttyUSB0[,BAUD]): every GCS is warned of "
                         "a ship whose CPA is under --cpa-m within --tcpa-s; with --nmea-out its sentences go to OpenCPN")
    from usvmission.traffic.check import CPA_M, TCPA_S
    from usvmission.traffic.targets import STALE_S

    br.add_argument("--cpa-m", type=float, default=CPA_M, help=f"closest point of approach to warn at (default {CPA_M:g} m)")
    br.add_argument("--tcpa-s", type=float, default=TCPA_S, help=f"how far ahead to warn (default {TCPA_S:g} s)")
    br.add_argument("--ais-stale-s", type=float, default=STALE_S,
                    help=f"drop a ship not heard for this long (default {STALE_S:g} s)")
    br.add_argument("--corridor-m", type=float, default=100.0, help="corridor half-width in metres (default 100)")
    add_vessel_options(br)
    br.add_argument("--stats-s", type=float, default=5.0, help="seconds between statistics lines on a terminal (default 5; 0: none)")
    br.add_argument("--stats", action="store_true", help="print statistics even when not on a terminal")
    br.set_defaults(handler=cmd_bridge)
