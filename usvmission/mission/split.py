"""
A mission longer than the vehicle holds, split into missions that each start where the last one ended.

The items after home are taken in units (a NAV_WAYPOINT with the command items that follow it) and filled
greedily into missions of at most ``item_limit`` items. Each new mission has as its home the last waypoint of
the one before and repeats that mission's set-up items (the speed change). Where a split falls while a sensor
is on (between a line's start and end actions), the sensor is switched off last in the one mission and on
again first in the next, so it is never left running through the upload between them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

from usvmission.errors import MissionLimitError
from usvmission.mission.items import Mission, MissionItem, renumber
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType

#: Commands that move the vehicle: a unit of the split begins at each of them.
_NAV = frozenset({MavCmd.NAV_WAYPOINT})


def _is(item: MissionItem, other: MissionItem) -> bool:
    return item.command == other.command and item.same_as(other)


def split_mission(mission: Mission, item_limit: int,
                  switches: Sequence[tuple[MissionItem, MissionItem | None]] = ()) -> tuple[Mission, ...]:
    """
    ``mission`` as one or more missions of at most ``item_limit`` items each.

    Parameters
    ----------
    mission
        The whole mission (ArduPilot dialect: home at seq 0).
    item_limit
        Most items a vehicle holds, home included.
    switches
        (on, off) command pairs: after an ``on`` item the sensor runs until its ``off`` item.

    Raises
    ------
    MissionLimitError
        ``item_limit`` leaves no room for one waypoint with its actions after home and the set-up items.
    """
    items = list(mission.items)
    if len(items) <= item_limit:
        return (mission,)
    home_first = mission.dialect == "ardupilot"
    body_start = 1 if home_first else 0
    while body_start < len(items) and items[body_start].command not in _NAV:
        body_start += 1
    setup = [it for it in items[1 if home_first else 0:body_start] if not any(_is(it, on) for on, _ in switches)]
    active = next((pair for it in items[:body_start] for pair in switches if _is(it, pair[0])), None)
    units: list[list[MissionItem]] = []
    for it in items[body_start:]:
        if it.command in _NAV or not units:
            units.append([it])
        else:
            units[-1].append(it)
    reserve = 1 if any(off is not None for _, off in switches) else 0
    seq_of = {id(it): k for k, it in enumerate(items)}
    parts: list[tuple[MissionItem | None, list[MissionItem], dict[int, int]]] = []

    def head(home: MissionItem | None, on: tuple[MissionItem, MissionItem | None] | None) -> list[MissionItem]:
        return ([home] if home is not None else []) + setup + ([on[0]] if on is not None else [])

    home_item: MissionItem | None = items[0] if home_first else None
    current = head(home_item, active)
    origin: dict[int, int] = {}  # new index -> old seq, for task items
    last_nav: MissionItem | None = None
    for unit in units:
        if len(current) + len(unit) > item_limit - reserve and last_nav is not None:
            if active is not None and active[1] is not None:
                current.append(active[1])
            parts.append((last_nav, current, origin))
            home_item = (MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=last_nav.x, y=last_nav.y)
                         if home_first else None)
            current, origin = head(home_item, active), {}
        if len(current) + len(unit) > item_limit - reserve:
            raise MissionLimitError(f"an item limit of {item_limit} leaves no room for a waypoint and its "
                                    f"{len(unit) - 1} action(s) after {len(current)} set-up items")
        for it in unit:
            origin[len(current)] = seq_of[id(it)]
            current.append(it)
            for on, off in switches:
                if _is(it, on):
                    active = (on, off)
                elif off is not None and _is(it, off):
                    active = None
        last_nav = unit[0]
    parts.append((last_nav, current, origin))
    out = []
    homes = [(mission.home_lat_deg, mission.home_lon_deg)] + [(p[0].lat_deg, p[0].lon_deg) for p in parts[:-1]
                                                               if p[0] is not None]
    for (_, part, org), (lat, lon) in zip(parts, homes):
        old_to_new = {old: new for new, old in org.items()}
        tasks = {name: old_to_new[seq] for name, seq in mission.task_items.items() if seq in old_to_new}
        out.append(replace(mission, home_lat_deg=lat, home_lon_deg=lon, items=renumber(part, MissionType.MISSION),
                           task_items=tasks, eta_s=()))  # a part's times would count from the first part's start
    return tuple(out)
