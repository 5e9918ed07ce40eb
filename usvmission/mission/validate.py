"""
Checks every mission item before it goes anywhere: positions in range, frames and commands the dialect knows.

A ``.plan`` with latitude 123 must not be exported or "verified" (the vehicle stores what it is sent and
reads it back the same); this is the one place that decides what an item may hold.
"""

from __future__ import annotations

import math

from usvmission.errors import InvalidItemError, MissionLimitError
from usvmission.mission.fencestore import FenceStorage
from usvmission.mission.items import Mission, MissionItem
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType

#: Frames ArduPilot accepts for global items (LOCAL_NED is UNSUPPORTED_FRAME).
GLOBAL_FRAMES = frozenset({MavFrame.GLOBAL, MavFrame.GLOBAL_RELATIVE_ALT, MavFrame.GLOBAL_INT,
                           MavFrame.GLOBAL_RELATIVE_ALT_INT, MavFrame.GLOBAL_TERRAIN_ALT, MavFrame.GLOBAL_TERRAIN_ALT_INT})
#: Commands each mission type may hold.
COMMANDS = {
    MissionType.MISSION: frozenset({MavCmd.NAV_WAYPOINT, MavCmd.NAV_LOITER_UNLIM, MavCmd.NAV_LOITER_TURNS,
                                    MavCmd.NAV_LOITER_TIME, MavCmd.NAV_RETURN_TO_LAUNCH, MavCmd.DO_CHANGE_SPEED,
                                    MavCmd.DO_JUMP, MavCmd.DO_SET_RELAY, MavCmd.DO_SET_SERVO,
                                    MavCmd.DO_SET_CAM_TRIGG_DIST}),
    MissionType.FENCE: frozenset({MavCmd.NAV_FENCE_RETURN_POINT, MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                                  MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION, MavCmd.NAV_FENCE_CIRCLE_INCLUSION,
                                  MavCmd.NAV_FENCE_CIRCLE_EXCLUSION}),
    MissionType.RALLY: frozenset({MavCmd.NAV_RALLY_POINT}),
}
#: Commands whose item carries no position (x, y unused).
NO_POSITION = frozenset({MavCmd.DO_CHANGE_SPEED, MavCmd.NAV_RETURN_TO_LAUNCH, MavCmd.DO_JUMP, MavCmd.DO_SET_RELAY,
                         MavCmd.DO_SET_SERVO, MavCmd.DO_SET_CAM_TRIGG_DIST})


def check_item(it: MissionItem, mission_type: MissionType, seq: int) -> None:
    """
    One item, at position ``seq`` of its list.

    Raises
    ------
    InvalidItemError
    """
    kind = mission_type.name.lower()
    if it.seq != seq:
        raise InvalidItemError(kind, seq, f"has seq {it.seq}; items must be numbered 0, 1, 2, ... in order")
    if it.command not in COMMANDS[mission_type]:
        raise InvalidItemError(kind, seq, f"command {it.command.name} does not belong in a {kind} list")
    if it.command in NO_POSITION:
        return
    if it.frame not in GLOBAL_FRAMES:
        raise InvalidItemError(kind, seq, f"frame {it.frame.name} is not a global frame")
    lat, lon = it.x / 1e7, it.y / 1e7
    if not -90.0 <= lat <= 90.0:
        raise InvalidItemError(kind, seq, f"latitude {lat:g} is outside -90..90")
    if not -180.0 <= lon <= 180.0:
        raise InvalidItemError(kind, seq, f"longitude {lon:g} is outside -180..180")
    if not math.isfinite(it.z):
        raise InvalidItemError(kind, seq, "altitude is not a number")


def check_mission(mission: Mission) -> None:
    """
    Every mission, fence and rally item of a mission.

    Raises
    ------
    InvalidItemError
        Naming the list, the item and what is wrong with it.
    """
    for mtype, items in ((MissionType.MISSION, mission.items), (MissionType.FENCE, mission.fence),
                         (MissionType.RALLY, mission.rally)):
        for seq, it in enumerate(items):
            check_item(it, mtype, seq)


def check_fence_storage(mission: Mission, storage: FenceStorage = FenceStorage()) -> None:
    """
    The fence fits the vehicle's fence storage with its end marker (:mod:`usvmission.mission.fencestore`).

    Raises
    ------
    MissionLimitError
        Naming the bytes needed and held.
    """
    if mission.fence and not storage.fits(mission.fence):
        raise MissionLimitError(
            f"the fence needs {storage.items_bytes(mission.fence)} bytes, the vehicle's fence storage holds "
            f"{storage.usable_bytes} ({storage.capacity_bytes} less its end marker): export it again from the "
            "spec (the exporter fits the fence to the storage), or upload with --no-fence")
