"""Command-line handler of ``amend``: change the rest of a running mission and send it, the boat sailing on."""

from __future__ import annotations

import argparse
import math
import re
import time
from pathlib import Path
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
from usvmission.errors import AmendError, InputError
from usvmission.mission.mavenums import MavCmd, RoverMode

#: The vehicle should not reach its current waypoint within this many wall seconds of the upload (else Rover
#: would take the new mission's next item, past the amended one): ``amend`` waits for it to pass first.
UPLOAD_GUARD_S = 5.0
#: Wall seconds the speed is watched after the upload (how long the boat held, if it did).
HOLD_WATCH_S = 3.0
#: A boat slower than this counts as holding.
HOLD_BELOW_MPS = 0.3


def _numbers(text: str, option: str, n: tuple[int, ...], what: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        values = ()
    if len(values) not in n or not all(math.isfinite(v) for v in values):
        raise InputError(f"{option} {text!r}: expected {what}")
    return values


def _point(values: tuple[float, ...], option: str) -> None:
    if not (-90 <= values[0] <= 90 and -180 <= values[1] <= 180):
        raise InputError(f"{option} {values[0]:g},{values[1]:g}: latitude must be in -90..90 and longitude in -180..180")


def no_go_areas(args: argparse.Namespace) -> list[tuple[Any, str]]:
    """The no-go areas of ``--avoid FILE`` and ``--avoid-circle LAT,LON,RADIUS_M``: (lon/lat polygon, name)."""
    import shapely

    from usvmission.geo import metric_frame
    from usvmission.mission.formats.area import read_area

    out: list[tuple[Any, str]] = []
    for path in args.avoid or []:
        for k, rings in enumerate(read_area(Path(path), Path(path).stem, kind="no-go area"), 1):
            poly = shapely.Polygon([(lon, lat) for lat, lon in rings[0]], [[(lo, la) for la, lo in r] for r in rings[1:]])
            out.append((shapely.make_valid(poly), f"{Path(path).stem} {k}"))
    for k, text in enumerate(args.avoid_circle or [], 1):
        lat, lon, r = _numbers(text, "--avoid-circle", (3,), "LAT,LON,RADIUS_M")
        _point((lat, lon), "--avoid-circle")
        if r <= 0:
            raise InputError(f"--avoid-circle {text!r}: the radius must be more than 0 m")
        frame = metric_frame(lon, lat)
        ring = shapely.get_coordinates(shapely.Point(0, 0).buffer(r, 16).exterior)
        lons, lats = frame.to_lonlat(ring[:, 0], ring[:, 1])
        out.append((shapely.Polygon(list(zip(lons, lats))), f"circle {k}"))
    return out


def amendment_from_args(args: argparse.Namespace, clearance_m: float, areas: list[tuple[Any, str]]) -> Any:
    """The :class:`~usvmission.mission.amend.Amendment` the options ask for."""
    from usvmission.mission.amend import Amendment

    add = []
    for text in args.add or []:
        v = _numbers(text, "--add", (2, 3), "LAT,LON or LAT,LON,HOLD_S")
        _point(v, "--add")
        if len(v) == 3 and v[2] < 0:
            raise InputError(f"--add {text!r}: the hold must be 0 s or more")
        add.append((v[0], v[1], v[2] if len(v) == 3 else 0.0))
    change = Amendment(tuple(add), tuple(args.remove or ()), tuple(args.skip_line or ()),
                       tuple(a for a, _ in areas), clearance_m)
    if change.empty():
        raise InputError("amend: nothing to change: give --add, --remove, --skip-line, --avoid or --avoid-circle")
    return change


def default_output(plan: str | None) -> Path:
    """``STEM-amended.plan`` beside the plan (``-amended-2``, ... when amended again)."""
    if plan is None:
        raise InputError("amend: give --plan FILE (the amended plan is written beside it) or -o FILE.plan")
    p = Path(plan)
    m = re.fullmatch(r"(.*)-amended(?:-(\d+))?", p.stem)
    if m is None:
        return p.with_name(p.stem + "-amended.plan")
    return p.with_name(f"{m.group(1)}-amended-{int(m.group(2) or 1) + 1}.plan")


def _speed(link: Any) -> tuple[tuple[float, float] | None, float]:
    msg = link.recv({"GLOBAL_POSITION_INT"}, 5.0)
    if msg is None:
        return None, math.nan
    return (msg.lat / 1e7, msg.lon / 1e7), math.hypot(msg.vx, msg.vy) / 100.0


def _current(link: Any) -> int:
    from usvmission.vehicle.operations import mission_current

    found = mission_current(link, 5.0)
    if found is None:
        raise AmendError("the vehicle sends no MISSION_CURRENT: cannot tell which item it sails to")
    return found[0]


def _mode(link: Any) -> int:
    msg = link.recv({"HEARTBEAT"}, 3.0)
    while msg is not None and msg.get_srcComponent() != link.target.component:
        msg = link.recv({"HEARTBEAT"}, 3.0)
    return int(msg.custom_mode) if msg is not None else -1


class _Planner:
    """Plans the amended rest on the chart with the no-go areas, and judges it."""

    def __init__(self, args: argparse.Namespace, areas: list[tuple[Any, str]]) -> None:
        chart = chart_from_args(args, args.chart)
        self.chart = chart.adding("RESARE", [(g, {"RESTRN": "7", "OBJNAM": f"no-go area {name} (amend)"})
                                             for g, name in areas])
        self.vessel = vessel_from_args(args)
        self.args = args
        self.area: Any = None

    def amend(self, held: Any, current: int, boat: tuple[float, float], change: Any) -> Any:
        from usvmission.grid.model import build_for_points
        from usvmission.mission.amend import amend_mission
        from usvmission.routing.route import plan_route
        from usvmission.units import parse_hex_side

        points = [boat, *((it.lat_deg, it.lon_deg) for it in held.items[current:] if it.command == MavCmd.NAV_WAYPOINT),
                  *((a[0], a[1]) for a in change.add)]

        added = {(a[0], a[1]) for a in change.add}

        def name(p: tuple[float, float]) -> str:
            return "the boat" if p == boat else "the task point added" if p in added else "the waypoint"

        def attempt(model: Any) -> Any:
            def route(a: tuple[float, float], b: tuple[float, float]) -> list[tuple[float, float]]:
                found = plan_route(model, a, b, "guided", names=(name(a), name(b)))
                return [(float(p[0]), float(p[1])) for p in found.waypoints_latlon[1:-1]]

            return amend_mission(held, current, boat, change, route)

        _, amended = build_for_points(self.chart, self.vessel, parse_hex_side(self.args.hex_side), points, attempt,
                                      None, 0, policy_from_args(self.args), builder_from_args(self.args))
        return amended

    def judge(self, points: list[tuple[float, float]]) -> list[Any]:
        """The alarms of the polyline ``points`` (lat, lon) on the chart with the no-go areas."""
        from usvmission.routing.check import check_route

        report = check_route(self.chart, self.vessel, points, policy=policy_from_args(self.args), area=self.area)
        self.area = report.area
        return report.alarms


def _rest_points(mission: Any, current: int, boat: tuple[float, float]) -> list[tuple[float, float]]:
    return [boat, *((it.lat_deg, it.lon_deg) for it in mission.items[current:] if it.command == MavCmd.NAV_WAYPOINT)]


def _first_waypoint(mission: Any, current: int) -> tuple[float, float]:
    it = next(i for i in mission.items[current:] if i.command == MavCmd.NAV_WAYPOINT)
    return it.lat_deg, it.lon_deg


def cmd_amend(args: argparse.Namespace) -> int:
    """``usvmission amend --connect URL --chart CHART... [--add ...] [--remove N] [--skip-line N] [--avoid FILE]``."""
    from usvmission.cli.progress import warn
    from usvmission.cli.vehicle import open_link
    from usvmission.errors import MissionError
    from usvmission.geo import geodesic_distance_m, geodesic_length_m
    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.mavenums import MavResult
    from usvmission.mission.resume import (
        Progress,
        mission_digest,
        progress_path,
        read_progress,
        write_progress,
    )
    from usvmission.vehicle.operations import stored_mission, vehicle_fence
    from usvmission.vehicle.transfer import upload_and_verify

    vessel = vessel_from_args(args)
    areas = no_go_areas(args)
    change = amendment_from_args(args, vessel.hazard_clearance_m, areas)
    output = Path(args.output) if args.output else default_output(args.plan)
    planner = _Planner(args, areas)
    with open_link(args) as link:
        link.check_alone()
        held = stored_mission(link)
        if len(held.items) <= 1:
            raise AmendError("the vehicle holds no mission: upload one and start it (nothing to amend)")
        fence = vehicle_fence(link)
        t_seen = time.monotonic()
        boat, speed_mps = _speed(link)
        if boat is None:
            raise AmendError("the vehicle reports no position (no GPS fix?): cannot plan the rest from where it is")
        current = _current(link)
        for _ in range(3):
            amended = planner.amend(held, current, boat, change)
            rest = _rest_points(amended.mission, current, boat)
            alarms = planner.judge(rest)
            if alarms:
                raise AmendError(f"the amended rest is not safe by the chart ({plural(len(alarms), 'alarm')}; first: "
                                 f"{alarms[0].line()}): nothing sent")
            if fence is not None:
                outside = [p for p in rest[1:] if not fence(*p)[0]]
                if outside:
                    raise AmendError(f"{plural(len(outside), 'waypoint')} of the amended rest lie outside the fence the "
                                     f"vehicle holds (first: {outside[0][0]:.6f}, {outside[0][1]:.6f}): plan the mission "
                                     "again (usvmission plan) for a fence that holds it; nothing sent")
            now_boat, speed_mps = _speed(link)
            now_current = _current(link)
            wall_s = max(1e-3, time.monotonic() - t_seen)
            if now_boat is None or now_current != current:
                boat, current, t_seen = now_boat or boat, now_current, time.monotonic()
                continue  # it passed a waypoint meanwhile: plan again from there
            moved_mps = geodesic_distance_m(boat[1], boat[0], now_boat[1], now_boat[0]) / wall_s
            target = held.items[current]
            to_go = geodesic_distance_m(now_boat[1], now_boat[0], target.lon_deg, target.lat_deg)
            if target.command == MavCmd.NAV_WAYPOINT and to_go < target.param2 + moved_mps * UPLOAD_GUARD_S + 5.0:
                end = time.monotonic() + 120.0  # about to reach it: let it pass, then plan from there
                while time.monotonic() < end and _current(link) == current:
                    pass
                boat, _ = _speed(link)
                current, t_seen = _current(link), time.monotonic()
                if boat is None:
                    raise AmendError("the vehicle stopped reporting its position")
                continue
            if planner.judge([now_boat, _first_waypoint(amended.mission, current)]):
                boat, t_seen = now_boat, time.monotonic()
                continue  # from where it is now the first leg is not clear: plan again from here
            boat = now_boat
            break
        else:
            raise AmendError("the vehicle kept passing its waypoints while the rest was planned: amend again")
        left = [geodesic_length_m([p[1] for p in pts], [p[0] for p in pts])
                for pts in (_rest_points(held, current, boat), _rest_points(amended.mission, current, boat))]
        cruise = held.cruise_speed_mps or vessel.cruise_speed_mps
        data: dict[str, Any] = {
            "current": current, "boat": {"lat": round(boat[0], 7), "lon": round(boat[1], 7)},
            "items": {"before": len(held.items), "after": len(amended.mission.items)},
            "added": [{"seq": s, "lat": round(amended.mission.items[s].lat_deg, 7),
                       "lon": round(amended.mission.items[s].lon_deg, 7)} for s in amended.added],
            "removed": list(amended.removed), "in_no_go": list(amended.in_no_go),
            "no_go_areas": [name for _, name in areas], "rerouted_legs": amended.rerouted,
            "left_m": {"before": round(left[0], 1), "after": round(left[1], 1)},
            "left_s": round(left[1] / cruise, 1) if cruise > 0 else None, "notes": list(amended.notes),
            "file": str(output)}
        if args.dry_run:
            write_plan(amended.mission, output)
        else:
            mode = _mode(link)
            t0 = time.perf_counter()
            report = upload_and_verify(link.port(), amended.mission, fence=False, rally=False, readiness=link)
            upload_s = time.perf_counter() - t0
            write_plan(amended.mission, output)  # what is aboard now, whatever follows
            after = _current(link)
            if after != current and mode == RoverMode.AUTO:
                result, _ = link.command(MavCmd.DO_SET_MISSION_CURRENT, float(current))
                warn(f"the vehicle went on to item {after} during the upload: set back to item {current}, the first "
                     f"of the amended rest ({result.name})")
                if result != MavResult.ACCEPTED:
                    raise AmendError(f"the vehicle refused to go on from item {current} ({result.name}): it sails "
                                     f"item {after} of the amended mission")
            lowest = math.inf
            end = time.monotonic() + HOLD_WATCH_S
            held_s, last = 0.0, time.monotonic()
            while time.monotonic() < end:
                _, v = _speed(link)
                now = time.monotonic()
                if v == v:
                    lowest = min(lowest, v)
                    held_s += (now - last) if v < HOLD_BELOW_MPS else 0.0
                last = now
            data["uploaded"] = {"items": len(amended.mission.items), "verified": report.verified,
                                "upload_s": round(upload_s, 3),
                                "mode": RoverMode(mode).name if mode in set(RoverMode) else f"mode {mode}",
                                "speed_before_mps": round(speed_mps, 2),
                                "lowest_speed_after_mps": round(lowest, 2) if lowest < math.inf else None,
                                "held_s": round(held_s, 2)}
            digest = mission_digest(amended.mission)
            reached = tuple(it.seq for it in amended.mission.items[1:current] if it.command == MavCmd.NAV_WAYPOINT)
            new_path = progress_path(output)
            write_progress(new_path, Progress(digest, digest, tuple(range(len(amended.mission.items))), current,
                                              reached, boat[0], boat[1], 0.0))
            data["progress"] = str(new_path)
            if args.plan or args.progress:
                old_path = progress_path(args.plan, args.progress)
                try:
                    old: Progress | None = read_progress(old_path)
                except MissionError:  # no record before: one that points on to the amended plan is written
                    old = None
                if old is None:
                    held_d = mission_digest(held)
                    old = Progress(held_d, held_d, tuple(range(len(held.items))), current, (), boat[0], boat[1], 0.0)
                from dataclasses import replace

                write_progress(old_path, replace(old, amended_to=str(output.resolve()),
                                                 mission_digest=mission_digest(held)))
    if args.json:
        print_json(data)
        return 0
    print(f"amended the rest from item {current}: {plural(len(data['added']), 'task point')} added, "
          f"{plural(len(data['removed']), 'waypoint')} dropped ({len(data['in_no_go'])} in the no-go areas), "
          f"{plural(amended.rerouted, 'leg')} routed anew")
    for note in amended.notes:
        print(f"  {note}")
    eta = f", about {data['left_s'] / 60:.0f} min at {cruise:g} m/s" if data["left_s"] else ""
    print(f"left: {data['left_m']['before'] / 1852:.2f} nmi before, {data['left_m']['after'] / 1852:.2f} nmi now{eta}; "
          f"checked on the chart: no alarm")
    if "uploaded" in data:
        u = data["uploaded"]
        print(f"uploaded {u['items']} items in {u['upload_s']:.2f} s (read back and verified) while in {u['mode']}; "
              f"speed {u['speed_before_mps']:.1f} m/s before, lowest {u['lowest_speed_after_mps']} m/s in the "
              f"{HOLD_WATCH_S:g} s after (held {u['held_s']:.1f} s); progress kept in {data['progress']}")
    else:
        print("dry run: nothing sent to the vehicle")
    print(f"wrote {output}")
    return 0


def add_commands(sub: Any) -> None:
    """Register ``amend``."""
    p = sub.add_parser("amend", help="change the rest of a running mission (add or remove task points, skip survey "
                                     "lines, avoid a new area) and send it while the boat sails on")
    p.add_argument("--chart", nargs="+", required=True, help="chart(s): the changed legs are routed and the rest "
                                                             "checked on them")
    p.add_argument("--plan", metavar="FILE", help="the plan the vehicle flies: the amended plan is written beside it "
                                                  "(STEM-amended.plan) and its progress record points on to it "
                                                  "(default: none; then -o is needed)")
    p.add_argument("--progress", metavar="FILE", help="the plan's progress record (default: PLAN.progress.json)")
    p.add_argument("--add", action="append", metavar="LAT,LON[,HOLD_S]",
                   help="a task point to visit, put where it lengthens the rest least (repeatable; default none)")
    p.add_argument("--remove", action="append", type=int, metavar="N",
                   help="a waypoint of the rest not to visit, by its item number (repeatable; default none)")
    p.add_argument("--skip-line", action="append", type=int, metavar="N",
                   help="a survey line not to survey, numbered 1.. in the mission (repeatable; default none)")
    p.add_argument("--avoid", action="append", metavar="AREA",
                   help="a no-go area file (.geojson, .kml or .gpx polygons), kept clear by the hazard clearance "
                        "(repeatable; default none)")
    p.add_argument("--avoid-circle", action="append", metavar="LAT,LON,RADIUS_M",
                   help="a round no-go area, e.g. round a moored vessel (repeatable; default none)")
    p.add_argument("-o", "--output", metavar="FILE.plan", help="where the amended mission is written (default "
                                                               "STEM-amended.plan beside --plan)")
    p.add_argument("--dry-run", action="store_true", help="plan, check and write the amended mission; send nothing")
    add_link_options(p, "seconds to wait for the vehicle's heartbeat (default 10)", transfer=False)
    p.add_argument("--json", action="store_true", help="print the report as JSON on stdout")
    add_vessel_args(p)
    p.set_defaults(handler=cmd_amend)
