"""The MAVLink link's own socket handling (usvmission.vehicle.link)."""

from __future__ import annotations

import select
import socket
import threading
from typing import Any

import pytest

from usvmission.vehicle.link import MavlinkLink, open_mavfile


class StreamingVehicle:
    """
    A TCP vehicle that sends without pause, as ArduPilot's SITL at a speed-up does, and records how its ground
    station left: ``"eof"`` (closed: the vehicle read the end) or ``"reset"`` (RST: data it had sent was dropped).
    """

    def __init__(self) -> None:
        self.server = socket.create_server(("127.0.0.1", 0))
        self.port = self.server.getsockname()[1]
        self.sent = threading.Event()  # set once the ground station holds data it has not read
        self.end: str | None = None
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self) -> None:
        conn, _ = self.server.accept()
        conn.settimeout(5.0)
        total = 0
        try:
            while True:
                readable, writable, _ = select.select([conn], [conn], [], 5.0)
                if readable and not conn.recv(65536):
                    self.end = "eof"
                    return
                if writable:
                    total += conn.send(b"\xfe" * 4096)
                    if total > 64 * 1024:
                        self.sent.set()
        except (ConnectionResetError, BrokenPipeError):
            self.end = "reset"
        finally:
            conn.close()
            self.server.close()

    def ended(self) -> str | None:
        self.thread.join(timeout=10)
        return self.end


@pytest.mark.parametrize("how", ["pymavlink's close", "MavlinkLink.close"])
def test_a_tcp_link_closed_with_unread_data_is_closed_not_reset_by_ours_alone(how: str) -> None:
    """
    A ground station that closes a TCP socket holding unread data resets it; a reset with a kilobyte in flight
    froze ArduPilot's SITL for good (it waits for SERIAL0's output to be acknowledged). pymavlink's own close
    does reset it (the control: the vehicle here can tell); the link's close ends it with a FIN the vehicle reads.
    """
    vehicle = StreamingVehicle()
    url = f"tcp:127.0.0.1:{vehicle.port}"
    conn: Any = None
    link: MavlinkLink | None = None
    if how == "MavlinkLink.close":
        link = MavlinkLink(url)
    else:
        conn = open_mavfile(url, 240, 190)
    assert vehicle.sent.wait(10), "the vehicle never sent"
    if link is not None:
        link.close()
    else:
        conn.close()
    assert vehicle.ended() == ("eof" if how == "MavlinkLink.close" else "reset")
