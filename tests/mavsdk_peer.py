"""A MAVSDK autopilot (MissionRawServer) and ground station joined over UDP on loopback."""

from __future__ import annotations

import threading
import time
from typing import Any

from usvmission.sim.demo import free_udp_port


class MavsdkPeers:
    """An autopilot-side MissionRawServer listening on a port, and a MAVSDK GCS connected to it."""

    def __init__(self, port: int | None = None, with_gcs: bool = True) -> None:
        from mavsdk import ComponentType, Configuration, Mavsdk
        from mavsdk.plugins.mission_raw_server import MissionRawServer

        self.port = port or free_udp_port()
        self.autopilot = Mavsdk(Configuration.create_with_component_type(ComponentType.AUTOPILOT))
        self.autopilot.add_any_connection(f"udpin://127.0.0.1:{self.port}")
        self.component = self.autopilot.server_component()
        self.server = MissionRawServer(self.component)
        self.received: list[Any] = []
        self._lock = threading.Lock()
        self.server.subscribe_incoming_mission(self._on_mission)
        self.gcs: Any = None
        self.system: Any = None
        self.mission_raw: Any = None
        if with_gcs:
            from mavsdk.plugins.mission_raw import MissionRaw

            self.gcs = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
            self.gcs.add_any_connection(f"udpout://127.0.0.1:{self.port}")
            self.system = self.gcs.first_autopilot(10.0)
            assert self.system is not None, "MAVSDK GCS found no autopilot"
            self.mission_raw = MissionRaw(self.system)

    def close(self) -> None:
        """Destroy in dependency order (MAVSDK aborts if a plugin outlives its Mavsdk)."""
        for obj in (self.mission_raw, self.system, self.gcs, self.server, self.component, self.autopilot):
            if obj is not None:
                obj.destroy()
        self.mission_raw = self.system = self.gcs = None

    def _on_mission(self, result: Any, plan: Any, *rest: Any) -> None:
        with self._lock:
            self.received.append((result, list(plan.mission_items)))

    def wait_missions(self, n: int, timeout_s: float = 10.0) -> list[Any]:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            with self._lock:
                if len(self.received) >= n:
                    return list(self.received)
            time.sleep(0.02)
        with self._lock:
            return list(self.received)
