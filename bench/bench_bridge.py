"""
Bridge benchmark (issue 15): MAVLink frames forwarded per second, and the latency the bridge adds to 50 Hz
telemetry, against a direct connection, in one run. The bridge runs in its own process (`usvmission bridge`),
as a user runs it; the "vehicle" sends GLOBAL_POSITION_INT frames whose time_boot_ms carries a sequence number.

    python bench/bench_bridge.py [--seconds 10]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import threading
import time

from common import ROOT, cpu_note
from pymavlink import mavutil

from usvmission.sim.demo import free_udp_port


def measure(vehicle: object, receiver: object, rate_hz: float, seconds: float) -> tuple[list[float], int, float]:
    """Send at ``rate_hz`` (0: as fast as possible) for ``seconds``; latencies (s), frames received, wall time."""
    sent: dict[int, float] = {}
    latencies: list[float] = []
    got = [0]
    stop = threading.Event()

    def listen() -> None:
        while not stop.is_set():
            m = receiver.recv_match(type="GLOBAL_POSITION_INT", blocking=True, timeout=0.2)  # type: ignore[attr-defined]
            if m is not None:
                got[0] += 1
                t0 = sent.get(m.time_boot_ms)
                if t0 is not None:
                    latencies.append(time.perf_counter() - t0)

    thread = threading.Thread(target=listen, daemon=True)
    thread.start()
    start = time.perf_counter()
    k = 0
    while time.perf_counter() - start < seconds:
        k += 1
        sent[k] = time.perf_counter()
        vehicle.mav.global_position_int_send(k, 218300000, 1126630000, 0, 0, 0, 0, 0, 0)  # type: ignore[attr-defined]
        if rate_hz:
            time.sleep(max(0.0, start + k / rate_hz - time.perf_counter()))
    wall = time.perf_counter() - start
    time.sleep(0.5)
    stop.set()
    thread.join()
    return latencies, got[0], wall


def pair(bridged: bool) -> tuple[object, object, subprocess.Popen | None]:  # type: ignore[type-arg]
    vport, gport = free_udp_port(), free_udp_port()
    vehicle = mavutil.mavlink_connection(f"udpin:127.0.0.1:{vport}", source_system=1, source_component=1)
    receiver = mavutil.mavlink_connection(f"udpin:127.0.0.1:{gport}", source_system=255, source_component=190)
    proc = None
    if bridged:
        proc = subprocess.Popen([sys.executable, "-m", "usvmission", "bridge", "--connect", f"udpout:127.0.0.1:{vport}",
                                 "--out", f"udpout:127.0.0.1:{gport}", "--no-local", "--stats-s", "0"],
                                cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        vehicle.recv_match(type="HEARTBEAT", blocking=True, timeout=15)  # the bridge's heartbeat: it is up
    else:  # direct: the vehicle sends straight to the receiver
        vehicle.last_address = ("127.0.0.1", gport)
        if hasattr(vehicle, "clients"):  # pymavlink's udpin writes to every client it has heard
            vehicle.clients.add(("127.0.0.1", gport))
    receiver.mav.heartbeat_send(6, 8, 0, 0, 0)
    return vehicle, receiver, proc


def run(bridged: bool, seconds: float) -> dict[str, float]:
    vehicle, receiver, proc = pair(bridged)
    try:
        lat, got, wall = measure(vehicle, receiver, 50.0, seconds)
        _, burst_got, burst_wall = measure(vehicle, receiver, 0.0, min(seconds, 5.0))
    finally:
        if proc:
            proc.terminate()
            proc.wait()
        vehicle.close()  # type: ignore[attr-defined]
        receiver.close()  # type: ignore[attr-defined]
    lat.sort()
    return {"median_ms": 1e3 * statistics.median(lat), "p99_ms": 1e3 * lat[int(0.99 * (len(lat) - 1))],
            "worst_ms": 1e3 * lat[-1], "delivered": got / (50.0 * wall), "fps": burst_got / burst_wall}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=10.0)
    args = ap.parse_args()
    print(f"bench_bridge: 50 Hz GLOBAL_POSITION_INT for {args.seconds:g} s, then a burst; loopback UDP; {cpu_note()}")
    direct = run(False, args.seconds)
    bridged = run(True, args.seconds)
    for name, r in (("direct", direct), ("bridge", bridged)):
        print(f"{name:>7}: latency median {r['median_ms']:.3f} ms, p99 {r['p99_ms']:.3f} ms, worst {r['worst_ms']:.2f} ms; "
              f"50 Hz delivered {100 * r['delivered']:.1f} %; burst {r['fps']:.0f} frames/s")
    print(f"added latency: median {bridged['median_ms'] - direct['median_ms']:.3f} ms, p99 {bridged['p99_ms'] - direct['p99_ms']:.3f} ms; "
          f"burst throughput bridge/direct {bridged['fps'] / direct['fps']:.2f}")


if __name__ == "__main__":
    main()
