"""Helpers: a simulated boat on a free port and a raw pymavlink GCS socket to poke it."""

from __future__ import annotations

import time
from typing import Any

from usvmission.sim.demo import free_udp_port
from usvmission.sim.vehicle import SimConfig, SimVehicle


def start_boat(home_lat: float = 21.83, home_lon: float = 112.663, **kw: Any) -> tuple[SimVehicle, int]:
    port = free_udp_port()
    cfg = SimConfig(home_lat, home_lon, connect=f"udpin:127.0.0.1:{port}", **kw)
    return SimVehicle(cfg).start(), port


def raw_gcs(port: int, mavlink1: bool = False) -> Any:
    """A bare pymavlink connection (MAVLink 2 unless ``mavlink1``)."""
    from pymavlink import mavutil
    from pymavlink.dialects.v10 import ardupilotmega as v10
    from pymavlink.dialects.v20 import ardupilotmega as v20

    conn = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, source_component=190)
    codec = v10 if mavlink1 else v20
    conn.mav = codec.MAVLink(conn, srcSystem=255, srcComponent=190, use_native=False)
    conn.mav.heartbeat_send(6, 8, 0, 0, 0)
    end = time.monotonic() + 5.0  # like any GCS: wait until the booting vehicle says it is ACTIVE
    while time.monotonic() < end:
        hb = conn.recv_match(type="HEARTBEAT", blocking=True, timeout=0.5)
        if hb is not None and hb.system_status == 4:
            break
        conn.mav.heartbeat_send(6, 8, 0, 0, 0)
    return conn


CHATTER = "Field Elevation Set"  # what ArduPilot SITL repeats ~10 times a second


def wait(conn: Any, kind: str | list[str], timeout_s: float = 3.0) -> Any:
    """The next message of ``kind``, passing over the vehicle's repeated chatter text."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        msg = conn.recv_match(type=kind, blocking=True, timeout=end - time.monotonic())
        if msg is not None and not (msg.get_type() == "STATUSTEXT" and CHATTER in str(msg.text)):
            return msg
    return None
