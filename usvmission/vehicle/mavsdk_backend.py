"""
A second upload backend through MAVSDK's MissionRaw (the ``mavsdk`` package), for comparison.

The only module that imports mavsdk. MAVSDK's own client aborts on any error
ACK, INVALID_SEQUENCE included, so on a lossy link to ArduPilot it can fail
where :mod:`usvmission.mission_protocol` carries on.
"""

from __future__ import annotations

from typing import Any

from usvmission.errors import LinkError, LinkTimeout, MissionRejected
from usvmission.mission.items import Mission, MissionItem


def mavsdk_url(url: str) -> str:
    """pymavlink/MAVProxy connection string to MAVSDK's form."""
    if "://" in url:
        return url
    kind, _, rest = url.partition(":")
    table = {"udpin": "udpin://", "udpout": "udpout://", "udp": "udpin://", "tcp": "tcpout://", "tcpin": "tcpin://"}
    if kind in table:
        return table[kind] + rest
    if url.startswith("/dev/") or url.upper().startswith("COM"):
        dev, _, baud = url.partition(",")
        return f"serial://{dev}:{baud or 57600}"
    raise LinkError(f"cannot turn {url!r} into a MAVSDK connection string")


def _to_mavsdk(items: tuple[MissionItem, ...]) -> list[Any]:
    from mavsdk.plugins.mission_raw import MissionItem as MItem

    return [MItem(it.seq, int(it.frame), int(it.command), it.current, it.autocontinue, it.param1, it.param2,
                  it.param3, it.param4, it.x, it.y, it.z, int(it.mission_type)) for it in items]


class MavsdkUploader:
    """Connect with MAVSDK as a ground station and upload through MissionRaw."""

    def __init__(self, url: str, timeout_s: float = 10.0, verbose: bool = False) -> None:
        from mavsdk import ComponentType, Configuration, Mavsdk
        from mavsdk.logging import log_subscribe, log_unsubscribe
        from mavsdk.plugins.mission_raw import MissionRaw

        if verbose:
            log_unsubscribe()
        else:
            log_subscribe(lambda level, message, file, line: True)  # True: MAVSDK prints nothing itself

        self.mavsdk = Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))
        result = self.mavsdk.add_any_connection(mavsdk_url(url))
        if int(result) != 0:
            raise LinkError(f"MAVSDK cannot open {url}: {result}")
        self.system = self.mavsdk.first_autopilot(timeout_s)
        if self.system is None:
            self.close()
            raise LinkTimeout(f"autopilot HEARTBEAT on {url} (MAVSDK)", 0)
        self.raw = MissionRaw(self.system)

    def upload(self, mission: Mission, fence: bool = True, rally: bool = True) -> None:
        """Upload fence, mission and rally (our order); MAVSDK errors become MissionRejected naming the list."""
        from mavsdk.plugins.mission_raw import MissionRawError

        steps = []
        if fence and mission.fence:
            steps.append(("fence", self.raw.upload_geofence, mission.fence))
        steps.append(("mission", self.raw.upload_mission, mission.items))
        if rally and mission.rally:
            steps.append(("rally", self.raw.upload_rally_points, mission.rally))
        for kind, send, items in steps:
            try:
                send(_to_mavsdk(items))
            except MissionRawError as exc:
                result = getattr(getattr(exc, "result", None), "result", None)
                name = getattr(result, "name", None) or str(result or "error")
                raise MissionRejected(name, f"{kind} upload through MAVSDK") from None

    def close(self) -> None:
        """Destroy MAVSDK objects in dependency order."""
        for name in ("raw", "system", "mavsdk"):
            obj = getattr(self, name, None)
            if obj is not None:
                obj.destroy()
                setattr(self, name, None)
