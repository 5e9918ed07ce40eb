"""Command-line handler of ``resume``: go on with a mission that stopped, from a little before where it stopped."""

from __future__ import annotations

import argparse
from typing import Any

from usvmission.cli.common import (
    add_link_options,
    add_vessel_args,
    builder_from_args,
    chart_from_args,
    plural,
    policy_from_args,
    print_json,
    vessel_from_args,
)
from usvmission.errors import ResumeError

#: How many amendments in a row ``resume`` follows from the plan's record to the latest plan.
MAX_AMENDS = 50


def where_stopped(plan: Any, held: Any, record: Any, current_seq: int, boat: tuple[float, float],
                  rejoin_m: float) -> dict[str, Any]:
    """
    The leg the mission stopped on and where: from the progress record where it is of this plan (and the
    vehicle holds its mission, or none), else from the vehicle's MISSION_CURRENT where it holds the plan itself.

    Raises
    ------
    ResumeError
        Neither tells: no record, and MISSION_CURRENT at the first item (Rover resets it on disarm); or the
        vehicle holds another mission than the plan and the record's.
    """
    from usvmission.mission.mavenums import MavCmd
    from usvmission.mission.resume import along_leg, mission_digest, stop_on_leg

    plan_d, held_d = mission_digest(plan), mission_digest(held)
    holds_none = len(held.items) <= 1
    waypoints = [it.seq for it in plan.waypoints()]
    if record is not None and record.plan_digest == plan_d and record.current > 0:
        if not holds_none and record.mission_digest != held_d:
            raise ResumeError("the vehicle holds another mission than the one the progress record follows: resume "
                              "needs the vehicle's own record (or the plan uploaded again)")
        mapped = [s for s in record.plan_seq[record.current:] if s > 0 and s in waypoints]
        if not mapped:
            raise ResumeError("the progress record says the mission was already at its end: nothing to resume")
        leg_to = mapped[0]
        stop = (record.lat_deg, record.lon_deg)
        if record.plan_seq[record.current] < 0 and record.rejoin_m_along >= 0:  # stopped again before rejoining
            stop = along_leg(plan, leg_to, record.rejoin_m_along + rejoin_m)
        return {"leg_to": leg_to, "stop": stop, "reached": list(record.reached), "source": "progress record",
                "runs": record.runs}
    if held_d != plan_d:
        why = "and no progress record of it" if record is None else "and the progress record is of another plan"
        raise ResumeError(f"the vehicle holds {'no mission' if holds_none else 'another mission than the plan'} {why}: "
                          "nothing tells where it stopped")
    seq = current_seq
    while seq < len(plan.items) and plan.items[seq].command != MavCmd.NAV_WAYPOINT:
        seq += 1  # MISSION_CURRENT at a command: the leg is to the next waypoint
    if seq <= (waypoints[0] if waypoints else 1) or seq >= len(plan.items):
        raise ResumeError(f"the vehicle's MISSION_CURRENT is item {current_seq} (Rover sets item 1 on every disarm) and "
                          "there is no progress record (monitor --plan PLAN keeps one): nothing tells where it stopped")
    lat, lon, _, _ = stop_on_leg(plan, seq, *boat)
    return {"leg_to": seq, "stop": (lat, lon), "reached": [s for s in waypoints if s < seq],
            "source": "the vehicle's MISSION_CURRENT", "runs": 1}


def _transit(args: argparse.Namespace, boat: tuple[float, float], rejoin: tuple[float, float]) -> tuple[list[Any], str]:
    """The way from the boat to the rejoin point: by our router on the charts, else straight (said so)."""
    if not args.chart:
        return [], "straight (no --chart: the way back is not checked)"
    from usvmission.grid.model import build_for_points
    from usvmission.routing.route import plan_route
    from usvmission.units import parse_hex_side

    chart = chart_from_args(args, args.chart)
    vessel = vessel_from_args(args)

    def attempt(m: Any) -> Any:
        return plan_route(m, boat, rejoin, "guided", names=("the boat", "the rejoin point"))

    _, route = build_for_points(chart, vessel, parse_hex_side(args.hex_side), [boat, rejoin], attempt, None, 0,
                                policy_from_args(args), builder_from_args(args))
    inner = [tuple(p) for p in route.waypoints_latlon[1:-1]]
    return inner, f"by the chart ({plural(len(inner), 'waypoint')} between)"


def cmd_resume(args: argparse.Namespace) -> int:
    """``usvmission resume --connect URL --plan FILE [--progress FILE] [--chart CHART...] [--dry-run]``."""
    from usvmission.cli.progress import warn
    from usvmission.cli.vehicle import open_link
    from usvmission.errors import MissionError
    from usvmission.geo import geodesic_length_m
    from usvmission.mission.fence_area import fence_test
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.resume import (
        Progress,
        along_leg,
        leg_ends,
        mission_digest,
        progress_path,
        read_progress,
        resume_mission,
        stop_on_leg,
    )
    from usvmission.vehicle.operations import (
        StartCheck,
        mission_current,
        start_mission,
        stored_mission,
        vehicle_position,
    )
    from usvmission.vehicle.transfer import upload_and_verify

    if not args.rejoin_m >= 0:
        raise ResumeError(f"--rejoin-m {args.rejoin_m:g}: must be 0 or more metres")
    plan = read_mission_file(args.plan)
    path = progress_path(args.plan, args.progress)
    try:
        record = read_progress(path)
    except MissionError:
        if args.progress:  # a record named and not there is an error; the default one may not exist yet
            raise
        record = None
    for _ in range(MAX_AMENDS):  # amended under way: the amended plan and its own record go on from there
        if record is None or not record.amended_to:
            break
        warn(f"the mission was amended under way: resuming {record.amended_to}")
        plan, path = read_mission_file(record.amended_to), progress_path(record.amended_to)
        record = read_progress(path)
    with open_link(args) as link:
        held = stored_mission(link)
        found = mission_current(link, 5.0)
        current = found[0] if found is not None else 0
        boat = vehicle_position(link, 30.0)
        if boat is None:
            raise ResumeError("the vehicle reports no position (no GPS fix?): cannot plan the way back to the track")
        fence = fence_test(plan.fence)
        if fence is not None and not fence(*boat)[0]:
            raise ResumeError(f"the boat is outside the plan's geofence at {boat[0]:.6f}, {boat[1]:.6f}: bring it back "
                              "inside (the vehicle would not sail from there) and resume again")
        stopped = where_stopped(plan, held, record, current, boat, args.rejoin_m)
        leg_to, stop = stopped["leg_to"], stopped["stop"]
        _, _, done_m, length_m = stop_on_leg(plan, leg_to, *stop)
        transit, how = _transit(args, boat, along_leg(plan, leg_to, max(0.0, done_m - args.rejoin_m)))
        resumed = resume_mission(plan, leg_to, stop, boat, transit, args.rejoin_m)
        wps = [(resumed.mission.home_lat_deg, resumed.mission.home_lon_deg)] + [
            (it.lat_deg, it.lon_deg) for it in resumed.mission.waypoints()]
        left_m = geodesic_length_m([p[1] for p in wps], [p[0] for p in wps])
        speed = plan.cruise_speed_mps or vessel_from_args(args).cruise_speed_mps
        a, _ = leg_ends(plan, leg_to)
        data: dict[str, Any] = {
            "plan": str(args.plan), "stopped": {"leg_to": leg_to, "lat": round(stop[0], 7), "lon": round(stop[1], 7),
                                                 "along_leg_m": round(done_m, 1), "leg_m": round(length_m, 1),
                                                 "known_from": stopped["source"]},
            "boat": {"lat": round(boat[0], 7), "lon": round(boat[1], 7)},
            "rejoin": {"lat": round(resumed.rejoin_lat_deg, 7), "lon": round(resumed.rejoin_lon_deg, 7),
                       "before_stop_m": round(resumed.redone_m, 1), "way": how},
            "sensors_on_at_rejoin": [f"{it.command.name},{it.param1:g},{it.param2:g}" for it in resumed.sensor_items],
            "done_again_m": round(resumed.redone_m, 1),
            "left": {"waypoints": len(resumed.mission.waypoints()),
                     "plan_waypoints": sum(1 for s in resumed.plan_seq if s in {w.seq for w in plan.waypoints()}),
                     "distance_m": round(left_m, 1), "duration_s": round(left_m / speed, 1) if speed > 0 else None},
            "reached_before": stopped["reached"], "items": len(resumed.mission.items), "leg_start": list(a)}
        if args.output:
            write_plan(resumed.mission, args.output)
            data["files"] = [str(args.output)]
        if not args.dry_run:
            report = upload_and_verify(link.port(), resumed.mission, readiness=link)
            from usvmission.mission.resume import write_progress

            write_progress(path, Progress(mission_digest(plan), mission_digest(resumed.mission), resumed.plan_seq, 0,
                                          tuple(stopped["reached"]), boat[0], boat[1], 0.0, stopped["runs"] + 1,
                                          rejoin_m_along=max(0.0, done_m - resumed.redone_m)))
            said = start_mission(link, ready_timeout_s=args.ready_timeout_s,
                                 check=StartCheck(args.start_margin_m, None, resumed.mission), progress=warn)
            data["uploaded"] = {"items": len(resumed.mission.items), "verified": report.verified, "started": said[0]}
            data["progress"] = str(path)
    if args.json:
        print_json(data)
        return 0
    s = data["stopped"]
    print(f"stopped on the leg to item {leg_to}, {s['along_leg_m']:.0f} of {s['leg_m']:.0f} m along it (from the "
          f"{stopped['source']}); the boat is at {boat[0]:.6f}, {boat[1]:.6f}")
    sensors = (f"; then {', '.join(data['sensors_on_at_rejoin'])} again" if data["sensors_on_at_rejoin"] else "")
    print(f"rejoins {resumed.redone_m:.0f} m before the stop, at {resumed.rejoin_lat_deg:.6f}, "
          f"{resumed.rejoin_lon_deg:.6f}; the way there {how}{sensors}")
    left = data["left"]
    eta = f", about {left['duration_s'] / 60:.0f} min at {speed:g} m/s" if left["duration_s"] else ""
    print(f"done again: {resumed.redone_m:.0f} m; left: {plural(left['waypoints'], 'waypoint')}, "
          f"{left['distance_m'] / 1852:.2f} nmi{eta}")
    if "uploaded" in data:
        print(f"uploaded {data['uploaded']['items']} items (read back and verified) and started: "
              f"{data['uploaded']['started']}; progress kept in {path}")
    else:
        print("dry run: nothing sent to the vehicle")
    for f in data.get("files", []):
        print(f"wrote {f}")
    return 0


def add_commands(sub: Any) -> None:
    """Register ``resume``."""
    from usvmission.mission.resume import REJOIN_M

    p = sub.add_parser("resume", help="go on with a mission that stopped (reboot, battery swap, manual control, "
                                      "failsafe), from a little before where it stopped")
    p.add_argument("--plan", required=True, metavar="FILE", help="the mission as planned (.plan, .waypoints, ...)")
    p.add_argument("--progress", metavar="FILE",
                   help="the progress record monitor kept (default: PLAN.progress.json beside the plan)")
    p.add_argument("--chart", nargs="+", help="chart(s): the way back to the track is routed on them (else straight)")
    p.add_argument("--rejoin-m", type=float, default=REJOIN_M,
                   help=f"rejoin the interrupted leg this far before the stop (default {REJOIN_M:g} m: no gap in a line)")
    p.add_argument("--dry-run", action="store_true", help="plan and report the rest, send nothing")
    p.add_argument("-o", "--output", metavar="FILE.plan", help="also write the resumed mission as a .plan")
    p.add_argument("--ready-timeout-s", type=float, default=120.0,
                   help="seconds to wait for a vehicle still booting (default 120)")
    p.add_argument("--start-margin-m", type=float, default=25.0, help="how far from the resumed mission's start the "
                                                                     "boat may be (default 25 m)")
    add_link_options(p, "seconds to wait for the vehicle's heartbeat (default 10)", transfer=False)
    p.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
    add_vessel_args(p)
    p.set_defaults(handler=cmd_resume)
