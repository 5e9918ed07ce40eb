"""
How many bytes a fence takes in ArduPilot's storage, and whether it fits.

ArduPilot keeps a fence in a fixed block of storage (Rover on SITL and on most boards: 672 bytes, three areas of
160 + 256 + 256 bytes, ``libraries/StorageManager/StorageManager.cpp``). ``AC_PolyFence_loader::
fence_storage_space_required`` counts a 4-byte header, 2 bytes and 8 per vertex for each polygon, 13 bytes for a
circle and 9 for a return point. ``write_fence`` then writes a one-byte end-of-storage marker after the last item,
which that check forgets: a fence of exactly the capacity passes the check and then corrupts storage (the SITL
dies with "PANIC: Fence corrupt (offset=672)"; ``mavlink-facts.md`` 7.1). So a fence fits only when its bytes plus
the marker fit.

The numbers are a :class:`FenceStorage` value, so a board with another layout is one changed field.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from usvmission.mission.items import MissionItem
from usvmission.mission.mavenums import MavCmd

_POLYGON = (MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION, MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION)
_CIRCLE = (MavCmd.NAV_FENCE_CIRCLE_INCLUSION, MavCmd.NAV_FENCE_CIRCLE_EXCLUSION)

#: Rover's fence storage on SITL and most boards, bytes.
ARDUPILOT_FENCE_STORAGE_BYTES = 672


@dataclass(frozen=True)
class FenceStorage:
    """
    ArduPilot's fence storage layout.

    Parameters
    ----------
    capacity_bytes
        Size of the fence storage (Rover: 672).
    header_bytes, polygon_bytes, vertex_bytes, circle_bytes, return_point_bytes
        What ``fence_storage_space_required`` counts.
    end_marker_bytes
        The end-of-storage marker written after the last item and not counted by the vehicle's own check.
    """

    capacity_bytes: int = ARDUPILOT_FENCE_STORAGE_BYTES
    header_bytes: int = 4
    polygon_bytes: int = 2
    vertex_bytes: int = 8
    circle_bytes: int = 13
    return_point_bytes: int = 9
    end_marker_bytes: int = 1

    def __post_init__(self) -> None:
        least = self.polygons_bytes([3]) + self.end_marker_bytes
        if self.capacity_bytes < least:
            raise ValueError(f"a fence storage of {self.capacity_bytes} bytes cannot hold one triangle ({least} bytes)")

    @property
    def usable_bytes(self) -> int:
        """The most a fence may take and still leave room for the end marker."""
        return self.capacity_bytes - self.end_marker_bytes

    def polygons_bytes(self, vertex_counts: Sequence[int], circles: int = 0, return_point: bool = False) -> int:
        """Bytes of a fence made of polygons with these vertex counts (plus circles and a return point)."""
        if not vertex_counts and not circles and not return_point:
            return 0
        return (self.header_bytes + sum(self.polygon_bytes + self.vertex_bytes * n for n in vertex_counts)
                + self.circle_bytes * circles + (self.return_point_bytes if return_point else 0))

    def polygon_cost(self, vertices: int) -> int:
        """Bytes one more polygon of ``vertices`` vertices adds."""
        return self.polygon_bytes + self.vertex_bytes * vertices

    def items_bytes(self, items: Sequence[MissionItem]) -> int:
        """
        Bytes the vehicle's check counts for a list of fence items (polygons by their ``param1`` vertex count).

        A malformed polygon run (fewer items than its count) is counted by the items present, as the vehicle
        would refuse it anyway for its count.
        """
        counts: list[int] = []
        circles = 0
        ret = False
        k = 0
        while k < len(items):
            it = items[k]
            if it.command in _POLYGON:
                n = max(1, int(it.param1))
                run = 0
                while run < n and k + run < len(items) and items[k + run].command == it.command:
                    run += 1
                counts.append(run)
                k += run
                continue
            if it.command in _CIRCLE:
                circles += 1
            elif it.command == MavCmd.NAV_FENCE_RETURN_POINT:
                ret = True
            k += 1
        return self.polygons_bytes(counts, circles, ret)

    def fits(self, items: Sequence[MissionItem]) -> bool:
        """Whether the vehicle stores these fence items without corrupting its storage."""
        return self.items_bytes(items) <= self.usable_bytes
