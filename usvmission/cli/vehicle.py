"""Command-line handlers that talk to a vehicle: upload, download, start, monitor, sim, sitl, demo."""

from __future__ import annotations

import argparse
import json
import sys
import time
from typing import Any

from usvmission.cli.common import (
    LatLon,
    add_link_options,
    add_vessel_options,
    chart_from_args,
    policy_from_args,
    vessel_from_args,
)
from usvmission.errors import InputError, UsvMissionError
from usvmission.mission.files import read_mission_file

#: A TCP link that brings no heartbeat this long is opened again, until the connect timeout (a fresh TCP link to
#: the SITL twice got no heartbeat in 10-30 s on a loaded machine; one cause found since: a SITL frozen by a reset
#: link, see ``close_stream``, which no reopening cures).
TCP_REOPEN_S = 4.0
#: How often a TCP vehicle that refused the connection is tried again, within the connect timeout.
TCP_RETRY_S = 0.5


def open_link(args: argparse.Namespace) -> Any:
    """The vehicle's link of ``--connect`` (``--signing-key``, ``--sysid``, ``--timeout-s``), connected; a TCP vehicle
    that sends no heartbeat within a few seconds is opened again."""
    from usvmission.errors import LinkError, LinkTimeout
    from usvmission.vehicle.link import CONNECTION, MavlinkLink, parse_signing_key

    key = parse_signing_key(args.signing_key) if getattr(args, "signing_key", None) else None
    tcp = args.connect.startswith(("tcp:", "tcpin:"))
    wait_s = getattr(args, "timeout_s", None) or 10.0
    end = time.monotonic() + wait_s

    def opened() -> Any:
        """The link, opened. A TCP vehicle that refuses the connection is tried again until the timeout: ArduPilot's
        SITL listens again only once it notices the previous ground station left (`monitor` run right after
        `start` was refused)."""
        while True:
            try:
                return MavlinkLink(args.connect, signing_key=key)
            except LinkError as exc:
                if not args.connect.startswith("tcp:") or not CONNECTION.match(args.connect):
                    raise
                if time.monotonic() + TCP_RETRY_S > end:
                    raise LinkError(f"{exc} (tried for {wait_s:g} s)") from None
                time.sleep(TCP_RETRY_S)

    link = opened()
    while True:
        left = end - time.monotonic()
        try:
            link.connect(timeout_s=max(0.1, min(TCP_REOPEN_S, left) if tcp else left), system=getattr(args, "sysid", None))
            return link
        except LinkTimeout:
            link.close()
            if not tcp or end - time.monotonic() < 0.5:
                raise
            link = opened()
        except UsvMissionError:
            link.close()
            raise


def _transfer(args: argparse.Namespace) -> Any:
    from usvmission.vehicle.protocol import TransferParams

    return TransferParams(timeout_s=args.message_timeout_s, retries=args.retries, deadline_s=args.timeout_s or 0.0)


def _limits(args: argparse.Namespace) -> Any:
    from usvmission.mission.fencestore import FenceStorage
    from usvmission.vehicle.preflight import VehicleLimits

    size = getattr(args, "fence_storage_bytes", 672)
    try:
        return VehicleLimits(fence_storage=FenceStorage(size))
    except ValueError as exc:
        raise InputError(f"--fence-storage-bytes {size}: {exc}") from None


def do_upload(link: Any, mission: Any, fence: bool, rally: bool, transfer: Any, set_params: bool,
              limits: Any = None) -> dict[str, Any]:
    """Upload, verify and optionally set parameters; a JSON-ready summary."""
    from usvmission.cli.progress import bar_callback
    from usvmission.vehicle.preflight import VehicleLimits
    from usvmission.vehicle.transfer import upload_and_verify

    link.check_alone()  # nothing sent while it is unknown which vehicle this is
    update, close = bar_callback()
    t0 = time.perf_counter()
    try:
        report = upload_and_verify(link.port(), mission, fence=fence, rally=rally, params=transfer, progress=update,
                                   readiness=link, limits=limits or VehicleLimits())
    finally:
        close()
    link.check_alone("the upload")
    out: dict[str, Any] = {"uploaded": report.counts, "verified": report.verified, "time_s": time.perf_counter() - t0}
    if set_params:
        out["params"] = {}
        for name, value in mission.vehicle_params.items():
            got = link.set_param(name, value)
            if abs(got - value) > 1e-4 * max(1.0, abs(value)):
                from usvmission.errors import MissionVerifyError

                raise MissionVerifyError(f"parameter {name}: set {value:g}, vehicle reads back {got:g}")
            out["params"][name] = got
    return out


def cmd_upload(args: argparse.Namespace) -> int:
    """``usvmission upload --connect URL FILE``."""
    mission = read_mission_file(args.source)
    if args.set_params and not mission.vehicle_params:
        from usvmission.mission.files import param_file_of

        raise UsvMissionError(f"--set-params: no vehicle parameters found for {args.source}: "
                              f"{param_file_of(args.source)} does not exist (usvmission export and plan write one)")
    if args.backend == "mavsdk":
        return _upload_with_mavsdk(args, mission)
    limits = _limits(args)  # a bad option is refused before any link is opened
    if args.chart and mission.fence and not args.no_fence:
        from usvmission.cli.progress import warn
        from usvmission.mission.fence import land_inside

        land = land_inside(chart_from_args(args, args.chart), mission.fence)
        if land >= 1.0:
            warn(f"the geofence lets the boat reach {land:.0f} m^2 of charted land (LNDARE): plan the mission again "
                 "with usvmission plan, whose fences keep the land out")
    with open_link(args) as link:
        summary = do_upload(link, mission, not args.no_fence, not args.no_rally, _transfer(args), args.set_params,
                            limits)
        if args.no_fence:
            outside = waypoints_outside_vehicle_fence(link, mission)
            if outside:
                from usvmission.cli.progress import warn

                seq, lat, lon = outside[0]
                warn(f"{len(outside)} waypoint(s) lie outside the fence the vehicle already holds (first: item {seq} at "
                     f"{lat:.6f}, {lon:.6f}): where its fence is enabled the boat stops at the fence edge; upload the "
                     "mission's own fence (without --no-fence)")
                summary["outside_vehicle_fence"] = [{"seq": k, "lat": a, "lon": b} for k, a, b in outside]
    if args.json:
        json.dump(summary, sys.stdout, indent=2)
        print()
    else:
        counts = ", ".join(f"{v} {k}" for k, v in summary["uploaded"].items())
        print(f"uploaded and verified {counts} items in {summary['time_s']:.2f} s")
        for name, value in summary.get("params", {}).items():
            print(f"  {name} = {value:g}")
    return 0


def _upload_with_mavsdk(args: argparse.Namespace, mission: Any) -> int:
    """Upload through MAVSDK's MissionRaw, then read back and verify over our own link."""
    from usvmission.vehicle.mavsdk_backend import MavsdkUploader
    from usvmission.vehicle.preflight import preflight
    from usvmission.vehicle.transfer import verify_stored

    fence, rally = not args.no_fence, not args.no_rally
    preflight(mission, _limits(args), fence, rally)
    with open_link(args) as link:  # MAVSDK would upload into a booting ArduPilot and get NO_SPACE
        link.wait_ready()
    t0 = time.perf_counter()
    up = MavsdkUploader(args.connect, verbose=args.verbose)
    try:
        up.upload(mission, fence=fence, rally=rally)
    finally:
        up.close()
    with open_link(args) as link:
        report = verify_stored(link.port(), mission, fence, rally, _transfer(args))
    counts = ", ".join(f"{v} {k}" for k, v in report.counts.items())
    print(f"uploaded through MAVSDK and verified {counts} items in {time.perf_counter() - t0:.2f} s")
    return 0


def waypoints_outside_vehicle_fence(link: Any, mission: Any) -> list[tuple[int, float, float]]:
    """The mission's waypoints (seq, lat, lon) outside the fence the vehicle holds (none without a fence)."""
    from usvmission.vehicle.operations import vehicle_fence

    test = vehicle_fence(link)
    if test is None:
        return []
    return [(it.seq, it.lat_deg, it.lon_deg) for it in mission.waypoints() if not test(it.lat_deg, it.lon_deg)[0]]


def cmd_download(args: argparse.Namespace) -> int:
    """``usvmission download --connect URL -o FILE.plan``."""
    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.mavenums import MissionType
    from usvmission.vehicle.protocol import download
    from usvmission.vehicle.transfer import mission_from_download

    with open_link(args) as link:
        port = link.port()
        params = _transfer(args)
        parts = [download(port, t, params) for t in (MissionType.MISSION, MissionType.FENCE, MissionType.RALLY)]
        link.check_alone("the download")
    mission = mission_from_download(*parts)
    write_plan(mission, args.output)
    print(f"wrote {args.output}: {len(parts[0])} mission, {len(parts[1])} fence, {len(parts[2])} rally items")
    return 0


def position_from_vehicle(url: str) -> tuple[float, float]:
    """The vehicle's (lat, lon) over a link (for ``plan --from-vehicle``)."""
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import vehicle_position

    with MavlinkLink(url) as link:
        link.connect(timeout_s=10.0)
        pos = vehicle_position(link, 30.0)
    if pos is None:
        raise UsvMissionError(f"the vehicle on {url} reports no position (no GPS fix yet?): cannot plan from it")
    return pos


def leg_check_from_args(args: argparse.Namespace) -> Any:
    """A straight-leg check by the chart and vessel options (``check``'s alarms), or None without --chart."""
    if not getattr(args, "chart", None):
        return None
    from usvmission.routing.check import check_route

    chart = chart_from_args(args, args.chart)
    vessel, policy = vessel_from_args(args), policy_from_args(args)

    def leg(a: tuple[float, float], b: tuple[float, float]) -> str | None:
        report = check_route(chart, vessel, [a, b], [1], policy)
        if not report.alarms:
            return None
        f = report.alarms[0]
        name = f" {f.name!r}" if f.name else ""
        more = f" (and {len(report.alarms) - 1} more alarms)" if len(report.alarms) > 1 else ""
        return f"{f.object_class}{name}: {f.rule} at {f.lat_deg:.6f}, {f.lon_deg:.6f}{more}"

    return leg


def cmd_start(args: argparse.Namespace) -> int:
    """``usvmission start --connect URL [--plan FILE] [--chart CHART...]``."""
    from usvmission.vehicle.operations import StartCheck, start_mission

    expected = read_mission_file(args.plan) if args.plan else None
    check = StartCheck(args.start_margin_m, leg_check_from_args(args), expected)
    from usvmission.cli.progress import warn

    with open_link(args) as link:
        said = start_mission(link, ready_timeout_s=args.ready_timeout_s, check=check, progress=warn)
    print(f"mission started (AUTO, armed): {said[0]}")
    return 0


def cmd_monitor(args: argparse.Namespace) -> int:
    """``usvmission monitor --connect URL [--track FILE] [--until-complete] [--timeout-s S] [--chart CHART...]``."""
    from usvmission.cli.progress import bar_callback, warn
    from usvmission.output.track_geojson import TrackWriter
    from usvmission.vehicle.operations import monitor_mission

    watch = None
    if args.chart:
        from usvmission.charts.watch import DangerWatch

        watch = DangerWatch(chart_from_args(args, args.chart), vessel_from_args(args), policy_from_args(args))
    writer = TrackWriter(args.track) if args.track else None
    update, close = bar_callback()
    follows: dict[str, Any] = {"eta": None, "recorder": None}  # what follows the vehicle's mission, changed or not
    shown: dict[str, Any] = {"done": 0, "total": 0, "eta": "", "at": 0.0}

    def waypoints(done: int, total: int) -> None:
        shown.update(done=done, total=total)
        update("waypoints", done, total, shown["eta"])

    def eta_line(text: str) -> None:  # positions come several times a second: the bar is redrawn once a second
        shown["eta"] = text
        if shown["total"] and time.monotonic() - shown["at"] >= 1.0:
            shown["at"] = time.monotonic()
            update("waypoints", shown["done"], shown["total"], text)

    try:
        with open_link(args) as link:
            from usvmission.vehicle.eta import EtaTracker
            from usvmission.vehicle.operations import stored_mission

            held = stored_mission(link)
            shown["total"] = len(held.waypoints())  # the bar shows from the start, not from the first waypoint
            if args.plan or args.progress:
                from usvmission.mission.resume import progress_path
                from usvmission.vehicle.record import ProgressRecorder, start_record

                plan = read_mission_file(args.plan) if args.plan else None
                path = progress_path(args.plan, args.progress)
                follows["recorder"] = ProgressRecorder(path, start_record(path, held, plan),
                                                       waypoints=frozenset(it.seq for it in held.waypoints()))
            follows["eta"] = EtaTracker(held, eta_line)

            def on_event(event: Any, running: bool) -> None:
                follows["eta"](event, running)
                if follows["recorder"] is not None:
                    follows["recorder"](event, running)

            def on_mission(new: Any) -> None:  # amended under way: the bar, the ETA and the record follow it
                from usvmission.vehicle.record import follow

                shown["total"] = len(new.waypoints())
                follows["eta"] = EtaTracker(new, eta_line)
                if follows["recorder"] is not None:
                    follows["recorder"] = follow(follows["recorder"], new)
                    if follows["recorder"] is None:
                        warn("no progress record follows the vehicle's new mission (not changed by usvmission "
                             "amend): resume will not know where it stops")
                    else:
                        warn(f"progress kept in {follows['recorder'].path}")

            result = monitor_mission(link, timeout_s=args.timeout_s or 600.0, until_complete=args.until_complete,
                                     progress=waypoints, stall_s=args.stall_s,
                                     watch=watch, warn=warn, depth_at=watch.charted_depth if watch else None,
                                     track=writer.update if writer else None, silent_s=args.silent_s,
                                     reconnect_s=args.reconnect_s, mission=held, on_event=on_event,
                                     on_mission=on_mission)
    finally:
        close()
        if writer is not None:
            writer.flush()
        if follows["recorder"] is not None:
            follows["recorder"].flush()
    state = "complete" if result.completed else "not complete"
    extra = f", {len(result.warnings)} safety warnings" if watch is not None else ""
    print(f"mission {state}: {len(result.reached)} of {result.waypoints} waypoints reached in {result.mission_s:.0f} s "
          f"of mission time ({result.wall_s:.1f} s wall){extra}")
    return 0


def _sim_config(args: argparse.Namespace) -> Any:
    from usvmission.sim.vehicle import SimConfig

    water, frame = None, None
    if args.chart:
        from usvmission.sim.grounding import grounding_area

        water, frame = grounding_area(args.chart, args.draft_m)
    return SimConfig(args.home[0], args.home[1], connect=args.connect, speedup=args.speedup, water=water, frame=frame,
                     sysid=args.sysid)


def _refuse_port_in_use(url: str) -> None:
    """
    A ``udpin:`` port another process already listens on: pymavlink binds with SO_REUSEADDR, so a second boat
    would start silently on it and the vehicle commands would reach one boat or the other. A plain bind (no
    SO_REUSEADDR) fails where any socket holds the port.
    """
    import socket

    kind, _, rest = url.partition(":")
    if kind != "udpin":
        return
    host, _, port = rest.rpartition(":")
    probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        probe.bind((host, int(port)))
    except OSError:
        raise InputError(f"--connect {url}: UDP port {port} is already in use (another sim or ground station "
                         "listens there): stop it or choose another port") from None
    finally:
        probe.close()


def cmd_sim(args: argparse.Namespace) -> int:
    """``usvmission sim --home LAT,LON --connect URL [--chart ...] [--speedup N]``."""
    from usvmission.sim.vehicle import SimVehicle

    _refuse_port_in_use(args.connect)
    vehicle = SimVehicle(_sim_config(args))
    print(f"simulated boat on {args.connect} (home {args.home[0]}, {args.home[1]}, speed-up {args.speedup:g}); Ctrl-C stops",
          flush=True)
    try:
        vehicle.run()
    except KeyboardInterrupt:
        pass
    finally:
        vehicle.stop()
        print(f"stopped: {len(vehicle.reached)} items reached, {len(vehicle.groundings)} grounding samples")
    return 0


def cmd_sitl_ardupilot(args: argparse.Namespace) -> int:
    """``usvmission sitl ardupilot --home LAT,LON [--speedup N] [--instance I] [--sysid N] [--serial1 URL]``."""
    from pathlib import Path

    from usvmission.sim import ardupilot

    if args.instance < 0 or args.instance > 100:
        raise InputError(f"--instance {args.instance}: must be 0 to 100 (its ports are 5760 + 10 x instance)")
    sitl = ardupilot.start(args.home[0], args.home[1], args.speedup, instance=args.instance,
                           workdir=Path.cwd() / (f"sitl-run-{args.instance}" if args.instance else "sitl-run"),
                           serial1=args.serial1, params={"SYSID_THISMAV": args.sysid} if args.sysid != 1 else None)
    serial1 = f"; SERIAL1 to {args.serial1}" if args.serial1 else ""
    # the simulation runs only once SERIAL0 has a client: with SERIAL1 the link, this process is that client
    drain = sitl.serial0_client() if args.serial1 else None
    print(f"ArduPilot Rover SITL (motorboat, SYSID_THISMAV {args.sysid}) listening: connect with --connect "
          f"{sitl.url}{serial1}", flush=True)
    try:
        sitl.process.wait()
    except KeyboardInterrupt:
        pass
    finally:
        if drain is not None:
            drain.close()
        sitl.stop()
    return 0


def add_commands(sub: Any) -> None:
    """Register the vehicle subcommands."""
    link_args = add_link_options

    up = sub.add_parser("upload", help="upload a mission (with fence and rally), read it back and verify")
    up.add_argument("source", help="FILE.plan, FILE.waypoints or SPEC.toml")
    link_args(up, "wall-clock seconds for each transfer (default: scaled to the item count)")
    up.add_argument("--fence-storage-bytes", type=int, default=672,
                    help="the vehicle's fence storage in bytes (default 672: ArduPilot Rover; the fence must fit it "
                         "with its end marker)")
    up.add_argument("--no-fence", action="store_true", help="do not upload the geofence")
    up.add_argument("--no-rally", action="store_true", help="do not upload the rally point")
    up.add_argument("--chart", nargs="+", help="chart(s): warn when the mission's geofence lets the boat reach "
                                               "charted land")
    up.add_argument("--set-params", action="store_true", help="also set WP_RADIUS and the other vehicle parameters")
    up.add_argument("--backend", choices=["pymavlink", "mavsdk"], default="pymavlink",
                    help="who sends the mission (default pymavlink: ours); either way it is read back and verified")
    up.add_argument("--verbose", action="store_true", help="show MAVSDK's own log output")
    up.add_argument("--json", action="store_true", help="print the result as JSON on stdout")
    up.set_defaults(handler=cmd_upload)

    down = sub.add_parser("download", help="download mission, fence and rally into a .plan")
    link_args(down, "wall-clock seconds for each transfer (default: scaled to the item count)")
    down.add_argument("-o", "--output", required=True, metavar="FILE.plan", help="where to write the downloaded mission")
    down.set_defaults(handler=cmd_download)

    start = sub.add_parser("start", help="set AUTO, arm and start the mission")
    link_args(start, "wall-clock seconds to wait for the vehicle's first heartbeat (default 10)")
    start.add_argument("--ready-timeout-s", type=float, default=120.0,
                       help="seconds to wait for the vehicle to be ready to arm, as it reports it (its pre-arm checks, "
                            "GPS fix; default 120, enough for a cold start)")
    start.add_argument("--plan", metavar="FILE", help="the mission the vehicle must hold (.plan, .waypoints, ...): "
                                                      "refuse to start another")
    start.add_argument("--start-margin-m", type=float, default=25.0,
                       help="how far beyond WP_RADIUS the boat may be from the first waypoint (default 25 m)")
    start.add_argument("--chart", nargs="+", help="chart(s): start from farther away only when the straight leg to "
                                                  "the first waypoint is safe by them for the vessel")
    add_vessel_options(start)
    start.set_defaults(handler=cmd_start)

    mon = sub.add_parser("monitor", help="follow the mission; exit 0 when it completes")
    link_args(mon, "without --until-complete: wall-clock seconds to watch (default 600); with it there is no "
                   "deadline, only the stall checks. Either way it also bounds the wait for the vehicle's first "
                   "heartbeat (default 10 s)")
    mon.add_argument("--track", help="write the track as GeoJSON")
    mon.add_argument("--plan", metavar="FILE", help="the mission as planned: keep a progress record for `resume` "
                                                    "(PLAN.progress.json beside it unless --progress)")
    mon.add_argument("--progress", metavar="FILE", help="where to keep the progress record (written atomically as the "
                                                        "mission goes)")
    mon.add_argument("--until-complete", action="store_true", help="exit 0 when the mission completes, 1 otherwise")
    mon.add_argument("--stall-s", type=float, default=60.0,
                     help="vehicle seconds without coming nearer the next waypoint before the mission counts as "
                          "stuck (default 60; a hold extends it)")
    mon.add_argument("--silent-s", type=float, default=15.0,
                     help="wall seconds without any message before the vehicle counts as gone (default 15)")
    mon.add_argument("--reconnect-s", type=float, default=60.0,
                     help="how long a lost connection (a rebooted TCP vehicle) is opened again for (default 60 s)")
    mon.add_argument("--chart", nargs="+", help="chart(s): warn when the vehicle leaves navigable water for the vessel")
    add_vessel_options(mon)
    mon.set_defaults(handler=cmd_monitor)

    sim = sub.add_parser("sim", help="run the simulated boat (answers as ArduPilot Rover)")
    sim.add_argument("--home", action=LatLon, required=True, metavar="LAT,LON", help="where the boat starts, decimal degrees")
    sim.add_argument("--connect", default="udpin:127.0.0.1:14550", help="where the boat listens (default udpin:127.0.0.1:14550, loopback only)")
    sim.add_argument("--chart", nargs="*", help="chart(s) for grounding detection")
    sim.add_argument("--sysid", type=int, default=1, choices=range(1, 256), metavar="N",
                     help="its MAVLink system id, SYSID_THISMAV (default 1; several boats sharing a link differ by it)")
    sim.add_argument("--draft-m", type=float, default=1.2, help="draft in metres for grounding on the chart (default 1.2)")
    sim.add_argument("--speedup", type=float, default=1.0, help="simulated seconds per wall second (default 1)")
    sim.set_defaults(handler=cmd_sim)

    sitl = sub.add_parser("sitl", help="ArduPilot SITL").add_subparsers(dest="sitl_command", required=True)
    ap = sitl.add_parser("ardupilot", help="start ArduPilot Rover SITL as a motorboat (ardurover on PATH or $ARDUROVER)")
    ap.add_argument("--home", action=LatLon, required=True, metavar="LAT,LON", help="where the boat starts, decimal degrees")
    ap.add_argument("--speedup", type=float, default=1.0, help="ArduPilot SITL speed-up (default 1)")
    ap.add_argument("--instance", type=int, default=0, metavar="I",
                    help="SITL's -I: its ports move up by 10 x I, so several boats run side by side (default 0)")
    ap.add_argument("--sysid", type=int, default=1, choices=range(1, 256), metavar="N",
                    help="its SYSID_THISMAV (default 1; several boats sharing a link differ by it)")
    ap.add_argument("--serial1", metavar="URL",
                    help="SITL's --serial1, such as udpclient:127.0.0.1:14550: SERIAL1 sends there, as a telemetry "
                         "radio would (several boats to one port: one link for `bridge`) (default: TCP 5762 + 10 x I)")
    ap.set_defaults(handler=cmd_sitl_ardupilot)
