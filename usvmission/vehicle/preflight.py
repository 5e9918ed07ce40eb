"""
What a vehicle can store, and the checks made before anything is sent to it.

ArduPilot truncates its stored mission as soon as an upload starts (``mavlink-facts.md`` 1.4), so a mission it
will refuse must be refused here, before the first message: then the vehicle keeps its old mission.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace

from usvmission.errors import MissionLimitError
from usvmission.mission.fencestore import FenceStorage
from usvmission.mission.items import ARDUPILOT_ITEM_LIMIT, Mission
from usvmission.mission.mavenums import MissionType
from usvmission.mission.validate import check_fence_storage, check_mission

#: Fence items of one polygon that fit Rover 4.6.2's 672-byte fence storage (its MISSION_COUNT limit is 84, but
#: the bytes bind first: ``mavlink-facts.md`` 7.1). Several polygons fit fewer: see :class:`FenceStorage`.
ARDUPILOT_FENCE_ITEMS = 83
ARDUPILOT_RALLY_ITEMS = 100
_ONLY_N = re.compile(r"Only (\d+) items are supported")


@dataclass(frozen=True)
class VehicleLimits:
    """
    Items a vehicle stores, by list.

    Parameters
    ----------
    mission_items
        Mission items, home included (ArduPilot: 655).
    fence_items
        Fence items (ArduPilot SITL: 83; real boards differ, learned from the vehicle's STATUSTEXT).
    rally_items
        Rally points.
    fence_storage
        How the vehicle stores a fence, in bytes (Rover: 672, end marker included).
    """

    mission_items: int = ARDUPILOT_ITEM_LIMIT
    fence_items: int = ARDUPILOT_FENCE_ITEMS
    rally_items: int = ARDUPILOT_RALLY_ITEMS
    fence_storage: FenceStorage = FenceStorage()

    def of(self, mission_type: MissionType) -> int:
        """The limit of one list."""
        return {MissionType.MISSION: self.mission_items, MissionType.FENCE: self.fence_items,
                MissionType.RALLY: self.rally_items}[mission_type]

    def learned(self, mission_type: MissionType, texts: list[str]) -> VehicleLimits:
        """
        The limits after the vehicle said "Only N items are supported" (ArduPilot's NO_SPACE text).

        For a fence ArduPilot counts its return point and closing item in N, so N - 1 items fit.
        """
        found = [int(m.group(1)) for t in texts if (m := _ONLY_N.search(t))]
        if not found:
            return self
        n = found[-1] - (1 if mission_type == MissionType.FENCE else 0)
        if mission_type == MissionType.MISSION:
            return replace(self, mission_items=n)
        if mission_type == MissionType.FENCE:
            return replace(self, fence_items=n)
        return replace(self, rally_items=n)


def preflight(mission: Mission, limits: VehicleLimits, fence: bool = True, rally: bool = True) -> None:
    """
    Everything that can be checked before sending: each item, and each list against the vehicle's limits.

    Raises
    ------
    InvalidItemError
        An item out of range or unknown to the dialect.
    MissionLimitError
        A list longer than the vehicle stores.
    """
    check_mission(mission)
    lists = [(MissionType.MISSION, mission.items)]
    if fence:
        lists.append((MissionType.FENCE, mission.fence))
    if rally:
        lists.append((MissionType.RALLY, mission.rally))
    for mtype, items in lists:
        limit = limits.of(mtype)
        if len(items) > limit:
            kind = mtype.name.lower()
            hint = {MissionType.MISSION: "densify fewer turns (arc_tolerance_m) or split the mission",
                    MissionType.FENCE: "lower [mission] fence_total_vertices, or upload with --no-fence",
                    MissionType.RALLY: "upload with --no-rally"}[mtype]
            raise MissionLimitError(f"{len(items)} {kind} items, the vehicle stores at most {limit}: {hint}; "
                                    "nothing was sent, the vehicle keeps its current mission")
    if fence:
        try:
            check_fence_storage(mission, limits.fence_storage)
        except MissionLimitError as exc:
            raise MissionLimitError(f"{exc}; nothing was sent, the vehicle keeps its current mission") from None
