"""
A live AIS source: a UDP port, a TCP server, or a serial receiver, read line by line without blocking.

``udp:PORT`` (or ``udp:HOST:PORT``) listens for datagrams, as AIS receivers and OpenCPN's UDP output send them;
``tcp:HOST:PORT`` connects to a server (AIS Dispatcher, a receiver's TCP port, MarineTraffic-style feeds);
``/dev/ttyUSB0[,BAUD]`` opens a serial receiver (38400 baud, AIS's NMEA rate, unless given).
"""

from __future__ import annotations

import re
import socket
from typing import Any

from usvmission.errors import AisFeedError

AIS_BAUD = 38400
FORMS = "udp:PORT, udp:HOST:PORT, tcp:HOST:PORT or /dev/ttyUSB0[,BAUD]"
_UDP = re.compile(r"^udp:(?:(?P<host>[^:]+):)?(?P<port>\d{1,5})$")
_TCP = re.compile(r"^tcp:(?P<host>[^:]+):(?P<port>\d{1,5})$")
_SERIAL = re.compile(r"^(?P<dev>(?:/dev/|COM)[^,]+)(?:,(?P<baud>\d+))?$")


class AisFeed:
    """
    One AIS source.

    Raises
    ------
    AisFeedError
        ``url`` is none of :data:`FORMS`, or it cannot be opened.
    """

    def __init__(self, url: str) -> None:
        self.url = url
        self.kind = "udp" if _UDP.match(url) else "tcp" if _TCP.match(url) else "serial" if _SERIAL.match(url) else ""
        if not self.kind:
            raise AisFeedError(f"--ais {url!r} is not an AIS source: use {FORMS}")
        self.conn: Any = None
        self._buf = b""
        self.open()

    def open(self) -> None:
        """(Re)open the source."""
        self.close()
        try:
            if self.kind == "udp":
                m = _UDP.match(self.url)
                assert m is not None
                s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
                s.bind((m.group("host") or "0.0.0.0", int(m.group("port"))))
                s.setblocking(False)
                self.conn = s
            elif self.kind == "tcp":
                m = _TCP.match(self.url)
                assert m is not None
                s = socket.create_connection((m.group("host"), int(m.group("port"))), timeout=5.0)
                s.setblocking(False)
                self.conn = s
            else:
                import serial

                m = _SERIAL.match(self.url)
                assert m is not None
                self.conn = serial.Serial(m.group("dev"), int(m.group("baud") or AIS_BAUD), timeout=0)
        except (OSError, ValueError) as exc:
            self.conn = None
            raise AisFeedError(f"--ais {self.url}: cannot open it ({getattr(exc, 'strerror', None) or exc})") from None

    def close(self) -> None:
        """Close the source."""
        if self.conn is not None:
            try:
                self.conn.close()
            except OSError:
                pass
        self.conn = None

    def fileno(self) -> int | None:
        """Its descriptor for ``select`` (None when closed)."""
        if self.conn is None:
            return None
        try:
            return int(self.conn.fileno())
        except (OSError, ValueError):
            return None

    def read_lines(self) -> list[str]:
        """The complete lines waiting; a part line is kept for the next read.

        Raises
        ------
        OSError
            The source broke (a TCP server closed, a receiver unplugged): reopen it later.
        """
        if self.conn is None:
            return []
        if self.kind == "udp":
            chunks = []
            while True:
                try:
                    data, _ = self.conn.recvfrom(65535)
                except BlockingIOError:
                    break
                chunks.append(data if data.endswith(b"\n") else data + b"\n")  # a datagram ends its lines
            data = b"".join(chunks)
        elif self.kind == "tcp":
            try:
                data = self.conn.recv(65535)
            except BlockingIOError:
                data = b""
            else:
                if not data:
                    raise ConnectionResetError("the AIS server closed the connection")
        else:
            data = self.conn.read(self.conn.in_waiting or 1)
        self._buf += data
        *lines, self._buf = self._buf.split(b"\n")
        if len(self._buf) > 4096:  # no newline in 4 KB: not NMEA; start afresh
            self._buf = b""
        return [ln.decode("ascii", "replace").strip() for ln in lines if ln.strip()]
