"""
A mission as the plain route a chart plotter exchanges: named points with hold time and arrived radius.

GPX and RTZ carry routes, not MAVLink items; :func:`route_points` takes the waypoints out of a mission
(home first, task points named) and :func:`mission_from_points` builds the mission back (home, then a
waypoint per point), so ``.plan -> .gpx -> .plan`` keeps positions, hold times and radii.
"""

from __future__ import annotations

from dataclasses import dataclass

from usvmission.mission.items import Mission, MissionItem, renumber, to_e7, waypoint
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType


@dataclass(frozen=True)
class RoutePoint:
    """One point of an exchanged route."""

    lat_deg: float
    lon_deg: float
    name: str = ""
    hold_s: float = 0.0
    arrived_radius_m: float = 0.0
    #: When the boat is there, seconds after it leaves (None: not known).
    eta_s: float | None = None


def route_points(mission: Mission) -> list[RoutePoint]:
    """
    Home, then every NAV_WAYPOINT, with each point's hold and radius, named as every export names them: task
    points by their names, home "home", the others ``WP<k>`` by their place ``k`` in this list (GPX, RTZ and
    the bridge's NMEA WPL / RTE alike).
    """
    names = {seq: name for name, seq in mission.task_items.items()}
    etas = mission.etas()
    out = [RoutePoint(mission.home_lat_deg, mission.home_lon_deg, "home", eta_s=0.0 if etas else None)]
    for k, it in enumerate(mission.waypoints(), start=1):
        out.append(RoutePoint(it.lat_deg, it.lon_deg, names.get(it.seq) or f"WP{k}", float(it.param1),
                              float(it.param2), etas[it.seq] if etas else None))
    return out


def mission_from_points(points: list[RoutePoint], cruise_speed_mps: float = 0.0) -> Mission:
    """A mission sailing through ``points``: the first is home (ArduPilot's item 0), the rest waypoints."""
    if len(points) < 2:
        raise ValueError(f"a route needs at least two points, got {len(points)}")
    home = points[0]
    items = [MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=to_e7(home.lat_deg), y=to_e7(home.lon_deg))]
    if cruise_speed_mps > 0:
        items.append(MissionItem(0, MavFrame.MISSION, MavCmd.DO_CHANGE_SPEED, param1=1.0, param2=cruise_speed_mps,
                                 param3=-1.0))
    tasks: dict[str, int] = {}
    for p in points[1:]:
        if p.name and not p.name.startswith("WP"):
            tasks[p.name] = len(items)
        items.append(waypoint(p.lat_deg, p.lon_deg, p.hold_s, p.arrived_radius_m))
    return Mission(home.lat_deg, home.lon_deg, renumber(items, MissionType.MISSION), task_items=tasks,
                   cruise_speed_mps=cruise_speed_mps)
