"""
Comparing a mission read back from a vehicle with the one uploaded.

Allowed normalisation (ArduPilot, ``mavlink-facts.md`` section 7): item 0 of a
mission reads back as the vehicle's real home; frames come back as their
non-INT variants (and MISSION as GLOBAL on DO_ items); NAV_WAYPOINT keeps only param1 (param2-4 read as 0); fence
items come back in frame GLOBAL with z = 0. Positions must match to the degE7.
"""

from __future__ import annotations

from usvmission.mission.items import MissionItem
from usvmission.mission.mavenums import MavCmd, MissionType

_KEPT_PARAMS = {
    MavCmd.NAV_WAYPOINT: (1,),
    MavCmd.NAV_RALLY_POINT: (),
    MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION: (1,),
    MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION: (1,),
    MavCmd.NAV_FENCE_CIRCLE_INCLUSION: (1,),
    MavCmd.NAV_FENCE_CIRCLE_EXCLUSION: (1,),
}


def compare(sent: tuple[MissionItem, ...], got: tuple[MissionItem, ...], mission_type: MissionType,
            home_at_zero: bool = True) -> list[str]:
    """Differences beyond the documented normalisation, one line each (empty: they match)."""
    kind = mission_type.name.lower()
    if len(sent) != len(got):
        return [f"{kind}: sent {len(sent)} items, vehicle holds {len(got)}"]
    out = []
    for a, b in zip(sent, got):
        if mission_type == MissionType.MISSION and home_at_zero and a.seq == 0:
            continue
        keep = _KEPT_PARAMS.get(a.command, (1, 2, 3, 4))
        if a.command != b.command:
            out.append(f"{kind} item {a.seq}: command {a.command.name} became {b.command}")
        elif not a.same_as(b, keep):
            out.append(f"{kind} item {a.seq}: sent {a.x},{a.y} p={[getattr(a, f'param{k}') for k in keep]} "
                       f"got {b.x},{b.y} p={[getattr(b, f'param{k}') for k in keep]}")
        elif (a.frame.non_int() != b.frame.non_int() and mission_type == MissionType.MISSION
              and a.command == MavCmd.NAV_WAYPOINT):  # DO_ items: MISSION reads back as GLOBAL
            out.append(f"{kind} item {a.seq}: frame {a.frame.name} became {b.frame}")
    return out
