"""
The live time to the end of a mission: the way still to sail (from the boat to the item it sails to, then every
waypoint after it, with their holds) at the boat's own speed over the ground, smoothed.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from usvmission.geo import geodesic_distance_m
from usvmission.mission.items import Mission
from usvmission.vehicle.watch import Current, Event, Position

#: Below this speed over the ground the boat is taken to be stopped: no estimate.
MOVING_MPS = 0.3
#: Weight of each new speed in the smoothed speed (positions come several times a second).
SMOOTHING = 0.1


def remaining_m(mission: Mission, seq: int, lat_deg: float, lon_deg: float) -> tuple[float, float]:
    """(metres still to sail, seconds of holds still to wait) from a boat sailing to item ``seq``."""
    wps = [it for it in mission.waypoints() if it.seq >= seq]
    dist, here = 0.0, (lat_deg, lon_deg)
    for it in wps:
        dist += geodesic_distance_m(here[1], here[0], it.lon_deg, it.lat_deg)
        here = (it.lat_deg, it.lon_deg)
    return dist, sum(max(0.0, it.param1) for it in wps)


class EtaTracker:
    """
    Feeds on the monitor's events; gives ``show`` a line such as ``ETA 00:12:30 (1.62 nmi at 2.2 m/s)``.

    Parameters
    ----------
    mission
        The mission the vehicle flies.
    show
        Called with each new estimate.
    """

    def __init__(self, mission: Mission, show: Callable[[str], None]) -> None:
        self.mission = mission
        self.show = show
        self.seq = 1
        self.sog_mps = math.nan
        self.eta_s: float | None = None

    def __call__(self, event: Event, running: bool) -> None:
        """One event of the monitor; ``running`` while the mission is under way."""
        if isinstance(event, Current) and event.seq > 0:
            self.seq = event.seq
        if not isinstance(event, Position) or not running or math.isnan(event.sog_mps):
            return
        self.sog_mps = event.sog_mps if math.isnan(self.sog_mps) else (
            (1 - SMOOTHING) * self.sog_mps + SMOOTHING * event.sog_mps)
        if self.sog_mps < MOVING_MPS:
            self.eta_s = None
            return
        dist, holds = remaining_m(self.mission, self.seq, event.lat_deg, event.lon_deg)
        self.eta_s = dist / self.sog_mps + holds
        h, rest = divmod(int(round(self.eta_s)), 3600)
        self.show(f"ETA {h:02d}:{rest // 60:02d}:{rest % 60:02d} ({dist / 1852:.2f} nmi at {self.sog_mps:.1f} m/s)")
