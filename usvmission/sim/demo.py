"""Flying a planned mission on the simulated boat, end to end over MAVLink (used by `demo` and the SITL tests)."""

from __future__ import annotations

import socket
import time
from collections.abc import Callable
from typing import Any

from usvmission.geo import geodesic_distance_m
from usvmission.mission.items import Mission
from usvmission.planner import PlanResult
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.operations import StartCheck, monitor_mission, start_mission
from usvmission.vehicle.protocol import TransferParams


def free_udp_port() -> int:
    """A free UDP port on loopback."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def fly(result: PlanResult, mission: Mission, speedup: float = 100.0, lossy: bool = False, timeout_s: float = 300.0,
        seed: int = 0, params: TransferParams | None = None,
        progress: Callable[[str, int, int], None] | None = None) -> dict[str, Any]:
    """Start the simulated boat at the start point, upload and verify, start, monitor to completion."""
    from usvmission.sim.grounding import grounding_area
    from usvmission.sim.relay import LossyRelay
    from usvmission.sim.vehicle import SimConfig, SimVehicle
    from usvmission.vehicle.transfer import upload_and_verify

    spec = result.spec
    water, frame = grounding_area([str(c) for c in spec.charts], spec.vessel.draft_m)
    port = free_udp_port()
    vehicle = SimVehicle(SimConfig(mission.home_lat_deg, mission.home_lon_deg, connect=f"udpin:127.0.0.1:{port}",
                                   speedup=speedup, water=water, frame=frame)).start()
    relay = LossyRelay(port, seed=seed, max_seconds=timeout_s + 60) if lossy else None
    url = f"udpout:127.0.0.1:{relay.port if relay else port}"
    try:
        with MavlinkLink(url) as link:
            link.connect(timeout_s=10)
            t0 = time.perf_counter()
            upload_and_verify(link.port(), mission, params=params or TransferParams(), readiness=link,
                              progress=progress)
            for name, value in mission.vehicle_params.items():
                link.set_param(name, value)
            upload_s = time.perf_counter() - t0
            start_mission(link, ready_timeout_s=20, check=StartCheck(expected=mission))
            mon = monitor_mission(link, timeout_s=timeout_s, mission=mission,
                                  progress=(lambda k, n: progress("mission", k, n)) if progress else None)
    finally:
        vehicle.stop()
        if relay:
            relay.close()
    names = {seq: name for name, seq in mission.task_items.items()}
    visited = [names[s] for s in vehicle.reached if s in names]
    lon, lat = vehicle.position_lonlat()
    end_lon, end_lat = (float(v) for v in result.route.lonlat[-1])  # the goal, or where an open end ends
    return {
        "upload_s": upload_s, "wall_s": mon.wall_s, "sim_time_s": vehicle.sim_time_s,
        "visited_order": visited, "reached": list(vehicle.reached), "groundings": len(vehicle.groundings),
        "goal_error_m": geodesic_distance_m(lon, lat, end_lon, end_lat),
        "track": [(t, la, lo) for t, la, lo in vehicle.track], "statustexts": list(vehicle.statustexts),
        "relay": relay.stats if relay else None,
    }
