"""
The path a mission sails: home, then every item with a position, in order.

Non-NAV items (DO_CHANGE_SPEED and the like) carry no geometry and are skipped; a RETURN_TO_LAUNCH sails
back to home; a DO_JUMP is noted, since the vehicle will repeat legs that a drawing shows once.
"""

from __future__ import annotations

from usvmission.mission.items import Mission
from usvmission.mission.mavenums import MavCmd

#: Commands whose item is a place the vehicle sails to.
POSITIONAL = frozenset({MavCmd.NAV_WAYPOINT, MavCmd.NAV_LOITER_UNLIM, MavCmd.NAV_LOITER_TURNS, MavCmd.NAV_LOITER_TIME})


def sailed_points(mission: Mission, item_limit: int = 655) -> tuple[list[tuple[float, float]], list[int], list[str]]:
    """
    ``(points (lat, lon), the item each leg ends at, notes)`` of a mission.

    Home starts the path when it is set (not 0, 0). The notes name items the vehicle will not fly as drawn.
    """
    home = (mission.home_lat_deg, mission.home_lon_deg)
    has_home = home != (0.0, 0.0)
    pts: list[tuple[float, float]] = [home] if has_home else []
    ends: list[int] = []
    notes: list[str] = []
    first = mission.items[0] if mission.items else None
    item0_home = first is not None and mission.dialect == "ardupilot" and first.command == MavCmd.NAV_WAYPOINT and (
        (has_home and (first.lat_deg, first.lon_deg) == home) or (first.x == 0 and first.y == 0))  # 0, 0: home unset
    start = 1 if item0_home else 0
    for it in mission.items[start:]:
        if it.command in POSITIONAL:
            pts.append((it.lat_deg, it.lon_deg))
            ends.append(it.seq)
        elif it.command == MavCmd.NAV_RETURN_TO_LAUNCH and has_home:
            pts.append(home)
            ends.append(it.seq)
        elif it.command == MavCmd.DO_JUMP:
            notes.append(f"item {it.seq} is a DO_JUMP to item {int(it.param1)} ({int(it.param2)} times): the vehicle "
                         "repeats legs that are checked once")
    if len(mission.items) > item_limit:
        notes.append(f"{len(mission.items)} mission items: more than the vehicle's {item_limit}; it will refuse the upload")
    legs = ends if has_home else ends[1:]
    return pts, legs, notes
