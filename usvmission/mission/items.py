"""
The mission model: MAVLink mission items built from a planned route. No I/O.

Items mirror MISSION_ITEM_INT; positions are held as int degE7 (rounded, not
truncated), so a planned point round-trips exactly through files and the wire.

From a route, for ArduPilot Rover (boat):

* seq 0 is home (the start point) - ArduPilot keeps item 0 for home; the
  ``px4`` dialect leaves it out;
* a DO_CHANGE_SPEED with the cruise speed in param2;
* one NAV_WAYPOINT per waypoint, frame GLOBAL_RELATIVE_ALT_INT, alt 0,
  param1 = hold time (a task point's dwell), param2 = arrived radius (QGC and
  PX4 read it; Rover ignores it and uses the WP_RADIUS parameter, reported in
  :attr:`Mission.vehicle_params`);
* turns: Rover has no arc item, so each safe turn arc becomes waypoints along
  it, spaced so that no chord strays more than ``arc_tolerance_m`` from the
  arc. Task points are never replaced by arcs (the boat must reach them);
* the item count is checked against the vehicle's limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from usvmission.errors import MissionLimitError
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.vessel import VesselProfile

#: ArduPilot SITL accepts 655 items including home; PX4 defaults to 500.
ARDUPILOT_ITEM_LIMIT = 655
PX4_ITEM_LIMIT = 500


def to_e7(deg: float) -> int:
    """Degrees to int degE7, rounded to nearest."""
    return int(round(deg * 1e7))


@dataclass(frozen=True)
class MissionItem:
    """One MISSION_ITEM_INT: positions in int degE7 (``x`` = lat, ``y`` = lon)."""

    seq: int
    frame: MavFrame
    command: MavCmd
    current: int = 0
    autocontinue: int = 1
    param1: float = 0.0
    param2: float = 0.0
    param3: float = 0.0
    param4: float = 0.0
    x: int = 0
    y: int = 0
    z: float = 0.0
    mission_type: MissionType = MissionType.MISSION

    @property
    def lat_deg(self) -> float:
        """Latitude in degrees."""
        return self.x / 1e7

    @property
    def lon_deg(self) -> float:
        """Longitude in degrees."""
        return self.y / 1e7

    def same_as(self, other: MissionItem, keep_params: tuple[int, ...] = (1, 2, 3, 4)) -> bool:
        """Equal item content (NaN equals NaN), comparing only the params in ``keep_params``."""
        def eq(a: float, b: float) -> bool:
            return (math.isnan(a) and math.isnan(b)) or abs(a - b) <= 1e-6 * max(1.0, abs(a))
        params = all(eq(getattr(self, f"param{k}"), getattr(other, f"param{k}")) for k in keep_params)
        return (self.command == other.command and self.x == other.x and self.y == other.y
                and eq(self.z, other.z) and params and self.mission_type == other.mission_type)


@dataclass(frozen=True)
class MissionParams:
    """
    How to turn a route into mission items.

    Parameters
    ----------
    dialect
        ``"ardupilot"`` (home at seq 0) or ``"px4"`` (no home item).
    item_limit
        Most items the vehicle accepts (home included).
    arc_tolerance_m
        Largest distance between a chord and the turn arc it replaces.
    densify_turns
        Replace turns with waypoints along their arcs.
    fence, rally
        Export a geofence and rally point.
    fence_margin_m
        Width of the operating area (inclusion fence) around the route.
    fence_max_vertices
        Vertices per fence polygon (ArduPilot: 255).
    fence_total_vertices
        Vertices over all fence polygons (at most 83 fit Rover's storage in one polygon).
    fence_storage_bytes
        The vehicle's fence storage (Rover: 672 bytes); the export never writes a fence that does not fit it
        with its end marker (:mod:`usvmission.mission.fencestore`).
    """

    dialect: Literal["ardupilot", "px4"] = "ardupilot"
    item_limit: int = ARDUPILOT_ITEM_LIMIT
    arc_tolerance_m: float = 1.0
    densify_turns: bool = True
    fence: bool = True
    rally: bool = True
    fence_margin_m: float = 400.0
    fence_max_vertices: int = 255
    fence_total_vertices: int = 83
    fence_storage_bytes: int = 672

    def __post_init__(self) -> None:
        if self.dialect not in ("ardupilot", "px4"):
            raise ValueError(f"dialect must be ardupilot or px4, got {self.dialect!r}")
        if self.item_limit < 3:
            raise ValueError("item_limit must be at least 3")
        if not (self.arc_tolerance_m > 0 and math.isfinite(self.arc_tolerance_m)):
            raise ValueError("arc_tolerance_m must be > 0")
        if not 3 <= self.fence_max_vertices <= 255 or self.fence_total_vertices < 3:
            raise ValueError("fence_max_vertices must be in 3..255 and fence_total_vertices >= 3")
        if self.fence_storage_bytes < 40:
            raise ValueError("fence_storage_bytes must be at least 40 (a header and one triangle)")


@dataclass(frozen=True)
class Mission:
    """Mission, fence and rally items, with the home point and what they mean."""

    home_lat_deg: float
    home_lon_deg: float
    items: tuple[MissionItem, ...]
    fence: tuple[MissionItem, ...] = ()
    rally: tuple[MissionItem, ...] = ()
    task_items: dict[str, int] = field(default_factory=dict)
    vehicle_params: dict[str, float] = field(default_factory=dict)
    cruise_speed_mps: float = 0.0
    dialect: str = "ardupilot"
    #: When the boat is at each item, seconds after it leaves (its arrival at a waypoint; a command item the time
    #: of the waypoint before it), one an item, or none; and the departure (s since 1970 UTC) where the plan had one.
    eta_s: tuple[float, ...] = ()
    depart_s: float | None = None

    def etas(self) -> tuple[float, ...] | None:
        """:attr:`eta_s` where it has one time an item (a mission changed since has none)."""
        return self.eta_s if self.eta_s and len(self.eta_s) == len(self.items) else None

    def waypoints(self) -> list[MissionItem]:
        """The NAV_WAYPOINT items after home."""
        start = 1 if self.dialect == "ardupilot" else 0
        return [i for i in self.items[start:] if i.command == MavCmd.NAV_WAYPOINT]


def renumber(items: list[MissionItem], mission_type: MissionType) -> tuple[MissionItem, ...]:
    """Sequence numbers 0.., ``current`` on the first item only, one mission type."""
    return tuple(replace(it, seq=k, current=1 if k == 0 else 0, mission_type=mission_type) for k, it in enumerate(items))


def waypoint(lat: float, lon: float, hold_s: float, arrived_m: float) -> MissionItem:
    """A NAV_WAYPOINT at alt 0 relative, yaw unchanged (NaN)."""
    return MissionItem(0, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, param1=float(hold_s),
                       param2=float(arrived_m), param4=math.nan, x=to_e7(lat), y=to_e7(lon))


#: Rover FENCE_TYPE bit of polygon fences, FENCE_ACTION "Hold" (ArduPilot Rover parameter docs).
FENCE_TYPE_POLYGON = 4
FENCE_ACTION_HOLD = 2


def vehicle_parameters(vessel: VesselProfile, fence: bool = False) -> dict[str, float]:
    """
    ArduPilot Rover parameters the mission expects: reach radius, speed, turn radius, and with a fence
    the fence switched on for polygons, holding on a breach.
    """
    out = {
        "WP_RADIUS": float(vessel.arrived_radius_m),
        "WP_SPEED": float(vessel.cruise_speed_mps),
        "TURN_RADIUS": float(min(vessel.min_turn_radius_m, 10.0)),
    }
    if fence:
        out.update({"FENCE_ENABLE": 1.0, "FENCE_TYPE": float(FENCE_TYPE_POLYGON), "FENCE_ACTION": float(FENCE_ACTION_HOLD)})
    return out


def densified_waypoints(
    lonlat: np.ndarray, stops: dict[int, tuple[str, float]], turns: list[tuple[int, np.ndarray]],
    index: dict[int, int] | None = None,
) -> list[tuple[float, float, float, str | None]]:
    """
    (lat, lon, hold_s, stop name) along a route, turns replaced by their arc points.

    ``turns`` holds (waypoint index, arc lon/lat points) for the turns to densify; ``index``, if given, is
    filled with each route waypoint's place in the output (its arc's last point where it is densified).
    """
    arcs = dict(turns)
    out: list[tuple[float, float, float, str | None]] = []

    def add(lat: float, lon: float) -> None:  # a point the last one already is (to 1e-7 degrees) is not added again
        if not out or (to_e7(lat), to_e7(lon)) != (to_e7(out[-1][0]), to_e7(out[-1][1])) or out[-1][2] > 0:
            out.append((lat, lon, 0.0, None))

    for k in range(1, len(lonlat)):
        if k in stops:
            name, dwell = stops[k]
            out.append((float(lonlat[k, 1]), float(lonlat[k, 0]), dwell, name))
        elif k in arcs:
            for lon, lat in arcs[k]:
                add(float(lat), float(lon))
        else:
            add(float(lonlat[k, 1]), float(lonlat[k, 0]))
        if index is not None:
            index[k] = len(out) - 1
    return out


def mission_items(
    home: tuple[float, float], points: list[tuple[float, float, float, str | None]],
    vessel: VesselProfile, params: MissionParams, after: dict[int, list[MissionItem]] | None = None,
    check_limit: bool = True,
) -> tuple[tuple[MissionItem, ...], dict[str, int]]:
    """
    Home, speed change and waypoints; task names mapped to their item seq.

    ``after`` holds command items to follow a point (by its index in ``points``; -1: before the first).
    """
    after = after or {}
    items: list[MissionItem] = []
    if params.dialect == "ardupilot":
        items.append(MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=to_e7(home[0]), y=to_e7(home[1])))
    items.append(MissionItem(0, MavFrame.MISSION, MavCmd.DO_CHANGE_SPEED, param1=1.0,
                             param2=float(vessel.cruise_speed_mps), param3=-1.0))
    items.extend(after.get(-1, []))
    tasks: dict[str, int] = {}
    for k, (lat, lon, hold, name) in enumerate(points):
        if name is not None:
            tasks[name] = len(items)
        items.append(waypoint(lat, lon, hold, vessel.arrived_radius_m))
        items.extend(after.get(k, []))
    if check_limit and len(items) > params.item_limit:
        raise MissionLimitError(
            f"mission has {len(items)} items but the vehicle accepts {params.item_limit}; "
            f"raise arc_tolerance_m (now {params.arc_tolerance_m:g} m), turn off densify_turns, or let "
            "`usvmission plan` split it into missions that each start where the last ended"
        )
    return renumber(items, MissionType.MISSION), tasks
