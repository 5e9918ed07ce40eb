"""
A lossy UDP relay on loopback for tests and benchmarks: drops, duplicates and
reorders datagrams between a ground station and a vehicle, seeded and bounded
in time.

The GCS sends to the relay's port; the relay forwards to the vehicle's port
and sends the vehicle's replies back to the last GCS address seen.

A vehicle that is itself the UDP client (ArduPilot SITL's ``--serial1 udpclient:HOST:PORT``: a connected socket
that takes datagrams only from that address) is served with ``vehicle_listen_port``: the relay's vehicle side
listens on that port and answers wherever the vehicle sends from.
"""

from __future__ import annotations

import random
import select
import socket
import threading
import time
from dataclasses import dataclass


@dataclass(frozen=True)
class Loss:
    """Per-datagram probabilities."""

    drop: float = 0.2
    duplicate: float = 0.05
    reorder: float = 0.05
    hold_s: float = 0.05


class LossyRelay:
    """Forward UDP datagrams between ``listen_port`` (GCS side) and ``vehicle_port`` with loss."""

    def __init__(self, vehicle_port: int | None, loss: Loss = Loss(), seed: int = 0, max_seconds: float = 600.0,
                 host: str = "127.0.0.1", vehicle_listen_port: int = 0) -> None:
        self.loss = loss
        self.rng = random.Random(seed)
        self.host = host
        self.vehicle: tuple[str, int] | None = (host, vehicle_port) if vehicle_port else None
        self.gcs_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.gcs_sock.bind((host, 0))
        self.veh_sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.veh_sock.bind((host, vehicle_listen_port))
        self.port = self.gcs_sock.getsockname()[1]
        self.gcs_addr: tuple[str, int] | None = None
        self.deadline = time.monotonic() + max_seconds
        self.stats = {"in": 0, "dropped": 0, "duplicated": 0, "reordered": 0, "up": 0, "down": 0, "vehicle_moves": 0}
        self.heard_s = {"up": 0.0, "down": 0.0}  # when each direction last carried a datagram
        self._held: list[tuple[float, socket.socket, bytes, tuple[str, int]]] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _emit(self, sock: socket.socket, data: bytes, addr: tuple[str, int]) -> None:
        self.stats["in"] += 1
        r = self.rng.random()
        if r < self.loss.drop:
            self.stats["dropped"] += 1
            return
        if self.rng.random() < self.loss.reorder:
            self.stats["reordered"] += 1
            self._held.append((time.monotonic() + self.loss.hold_s, sock, data, addr))
            return
        sock.sendto(data, addr)
        if self.rng.random() < self.loss.duplicate:
            self.stats["duplicated"] += 1
            sock.sendto(data, addr)

    def _run(self) -> None:
        while not self._stop.is_set() and time.monotonic() < self.deadline:
            ready, _, _ = select.select([self.gcs_sock, self.veh_sock], [], [], 0.01)
            for sock in ready:
                try:
                    data, addr = sock.recvfrom(65535)
                except OSError:
                    continue
                if sock is self.gcs_sock:
                    self.gcs_addr = addr
                    self.stats["up"] += 1
                    self.heard_s["up"] = time.monotonic()
                    if self.vehicle is not None:
                        self._emit(self.veh_sock, data, self.vehicle)
                else:
                    self.stats["down"] += 1
                    self.heard_s["down"] = time.monotonic()
                    if self.vehicle is None or self.vehicle[1] != addr[1]:
                        if self.vehicle is not None:
                            self.stats["vehicle_moves"] += 1  # another sender on the vehicle side
                        self.vehicle = addr  # a client vehicle: answer where it sends from
                    if self.gcs_addr is not None:
                        self._emit(self.gcs_sock, data, self.gcs_addr)
            now = time.monotonic()
            due = [h for h in self._held if h[0] <= now]
            self._held = [h for h in self._held if h[0] > now]
            for _, sock, data, addr in due:
                try:
                    sock.sendto(data, addr)
                except OSError:
                    pass

    def close(self) -> None:
        """Stop forwarding and close the sockets."""
        self._stop.set()
        self._thread.join(timeout=2)
        self.gcs_sock.close()
        self.veh_sock.close()
