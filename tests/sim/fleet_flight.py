"""
A fleet flown on the real autopilot, as an operator would fly it: one ArduPilot Rover SITL motorboat a boat (its own
``-I`` and SYSID_THISMAV) sending SERIAL1 to one UDP port, as through one multipoint radio; `usvmission bridge` owning
that link with a chart and each boat's plan watched; each boat's mission uploaded through the bridge with
``--sysid``, a `monitor` following each, the boats started together, flown to the end. Used by
``tests/sim/test_fleet_ardupilot.py`` and ``bench/bench_fleet_sitl.py``.
"""

from __future__ import annotations

import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from tests.conftest import DEMO_CHART, ROOT, sitl_instance

#: SERIAL1's stream rates (Hz) as an operator sets them for boats sharing one radio: positions twice a second,
#: status once, sensors and RC not at all (at speed-up 10 the full streams of three boats starved the ground side).
RADIO_STREAMS = {"SR1_RAW_SENS": 0.0, "SR1_EXT_STAT": 1.0, "SR1_RC_CHAN": 0.0, "SR1_RAW_CTRL": 0.0, "SR1_POSITION": 2.0,
                 "SR1_EXTRA1": 1.0, "SR1_EXTRA2": 1.0, "SR1_EXTRA3": 1.0, "SR1_ADSB": 0.0}
#: The monitors' ``--stall-s`` (vehicle seconds): they follow before the boats start, and the starts, given together
#: beside a second test run, took more than 600 s of vehicle time at speed-up 8 (75 s of wall time).
STALL_S = 2400.0
#: MAV_MISSION_STATE_COMPLETE in MISSION_CURRENT.mission_state.
MISSION_STATE_COMPLETE = 5


@dataclass(frozen=True)
class Boat:
    """One boat to fly: its name, system id, start and mission file."""

    name: str
    sysid: int
    lat_deg: float
    lon_deg: float
    plan: Path


class FleetRecorder(threading.Thread):
    """What a GCS behind the bridge hears of every boat: positions (sysid, vehicle ms since boot, wall s, lat, lon),
    STATUSTEXT (sysid, component, severity, text) and MISSION_CURRENT (sysid, its last ms, seq, mission state)."""

    def __init__(self, port: int) -> None:
        from pymavlink import mavutil

        super().__init__(daemon=True)
        self.conn = mavutil.mavlink_connection(f"udpin:127.0.0.1:{port}", source_system=250, source_component=190)
        self.rows: list[tuple[int, int, float, float, float]] = []
        self.texts: list[tuple[int, int, int, str]] = []
        self.current: list[tuple[int, int, int, int]] = []
        self._ms: dict[int, int] = {}
        self._halt = threading.Event()

    def run(self) -> None:
        while not self._halt.is_set():
            msg = self.conn.recv_match(type=["GLOBAL_POSITION_INT", "STATUSTEXT", "MISSION_CURRENT"], blocking=True,
                                       timeout=0.2)
            if msg is None:
                continue
            sid = msg.get_srcSystem()
            if msg.get_type() == "MISSION_CURRENT":
                self.current.append((sid, self._ms.get(sid, 0), int(msg.seq), int(getattr(msg, "mission_state", 0))))
            elif msg.get_type() == "STATUSTEXT":
                self.texts.append((sid, msg.get_srcComponent(), int(msg.severity), str(msg.text)))
            elif msg.lat or msg.lon:
                self._ms[sid] = int(msg.time_boot_ms)
                self.rows.append((sid, int(msg.time_boot_ms), time.monotonic(), msg.lat / 1e7, msg.lon / 1e7))

    def stop(self) -> None:
        self._halt.set()
        self.join(timeout=5)
        self.conn.close()


@dataclass
class Flight:
    """What was heard and said while the fleet flew."""

    recorder: FleetRecorder
    bridge_err: str = ""
    failures: list[str] = field(default_factory=list)
    #: What went other than planned but was recovered as an operator would (a `start` given again).
    notes: list[str] = field(default_factory=list)
    #: What MAVProxy, a second GCS behind the bridge, printed (with ``mavproxy``).
    mavproxy_text: str = ""

    def track(self, sysid: int) -> list[tuple[float, float, float]]:
        """A boat's positions as (0, lat, lon) rows, the shape the charted-water check takes."""
        return [(0.0, la, lo) for sid, _, _, la, lo in self.recorder.rows if sid == sysid]

    def flown_s(self, sysid: int) -> float:
        """A boat's time from its mission's start (item 1 current) to its end (MISSION_STATE_COMPLETE), on its clock."""
        mine = [(ms, seq, state) for sid, ms, seq, state in self.recorder.current if sid == sysid]
        begun = next(ms for ms, seq, _ in mine if seq >= 1)
        done = next(ms for ms, _, state in mine if state == MISSION_STATE_COMPLETE)
        return (done - begun) / 1000.0

    def passed_s(self, sysid: int) -> dict[int, float]:
        """When a boat passed each item (MISSION_CURRENT moved beyond it), seconds after its mission started."""
        mine = [(ms, seq) for sid, ms, seq, _ in self.recorder.current if sid == sysid]
        begun = next(ms for ms, seq in mine if seq >= 1)
        out: dict[int, float] = {}
        for ms, seq in mine:
            for passed in range(1, seq):
                out.setdefault(passed, (ms - begun) / 1000.0)
        return out

    def nearest_m(self, sysids: list[int]) -> tuple[float, tuple[int, int, float]]:
        """The nearest two boats came at one moment, and which two, how many wall seconds in: each track on the wall
        clock, compared every 0.1 s while both reported (all run at one speed-up, so a wall second is one time)."""
        from usvmission.geo import metric_frame

        rows = self.recorder.rows
        frame = metric_frame(rows[0][4], rows[0][3])
        tracks = {}
        for s in sysids:
            mine = np.array([(t, lo, la) for sid, _, t, la, lo in rows if sid == s])
            x, y = frame.to_xy(mine[:, 1], mine[:, 2])
            tracks[s] = (mine[:, 0], np.asarray(x), np.asarray(y))
        best: tuple[float, tuple[int, int, float]] = (float("inf"), (0, 0, 0.0))
        for i, a in enumerate(sysids):
            for b in sysids[i + 1:]:
                ta, tb = tracks[a][0], tracks[b][0]
                t = np.arange(max(ta[0], tb[0]), min(ta[-1], tb[-1]), 0.1)
                d = np.hypot(np.interp(t, ta, tracks[a][1]) - np.interp(t, tb, tracks[b][1]),
                             np.interp(t, ta, tracks[a][2]) - np.interp(t, tb, tracks[b][2]))
                k = int(np.argmin(d))
                if d[k] < best[0]:
                    best = (float(d[k]), (a, b, float(t[k] - t[0])))
        return best


def usvmission(*args: str) -> subprocess.Popen:  # type: ignore[type-arg]
    return subprocess.Popen([sys.executable, "-m", "usvmission", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def finished(proc: subprocess.Popen, timeout_s: float) -> tuple[int, str, str]:  # type: ignore[type-arg]
    """Its exit code, stdout and stderr (-9 once killed at the timeout)."""
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        return -9, out, err
    return proc.returncode, out, err


def speed_up(sysid: int, speedup: float) -> bytes:
    """
    PARAM_SET SIM_SPEEDUP, as bytes for a SITL's SERIAL0: the simulation runs ``speedup`` times real time from then
    on. The vehicle's 8 s mission-upload timeout runs on the simulation's clock: at speed-up 8 from the start it was
    1 s of wall time, and an upload under a second test run's load was refused (MAV_MISSION_ERROR).
    """
    from pymavlink.dialects.v20 import ardupilotmega as mav2

    enc = mav2.MAVLink(None, srcSystem=254, srcComponent=190)
    msg = enc.param_set_encode(sysid, 1, b"SIM_SPEEDUP", float(speedup), mav2.MAV_PARAM_TYPE_REAL32)
    return bytes(msg.pack(enc))


def fly(boats: list[Boat], workdir: Path, speedup: float, flight_timeout_s: float = 900.0,
        mavproxy: bool = False) -> Flight:
    """Fly ``boats`` to the end (see the module), with ``mavproxy`` MAVProxy behind the bridge too (until it has
    detected every boat, before the boats start: it took 60 % of a core through a three-boat flight, and the bridge
    then goes on sending to a ground station that has gone, as when an operator closes one); each step's failure is
    in :attr:`Flight.failures`."""
    from usvmission.sim import ardupilot
    from usvmission.sim.demo import free_udp_port

    radio, local, gcs, second = free_udp_port(), free_udp_port(), free_udp_port(), free_udp_port()
    sitls: list[Any] = []
    drains: list[Any] = []
    flight = Flight(FleetRecorder(gcs))
    flight.recorder.start()
    proxy = None
    if mavproxy:
        from tests.vehicle.test_mavproxy import MavProxy

        (workdir / "mavproxy").mkdir(exist_ok=True)
        proxy = MavProxy(f"udpin:127.0.0.1:{second}", workdir / "mavproxy")
    outs = [f"udpout:127.0.0.1:{gcs}", *([f"udpout:127.0.0.1:{second}"] if proxy else [])]
    bridge = usvmission("bridge", "--connect", f"udpin:127.0.0.1:{radio}", *[a for o in outs for a in ("--out", o)],
                        "--local", f"udpin:127.0.0.1:{local}", "--chart", str(DEMO_CHART), "--hazard-clearance-m",
                        "30", *[a for b in boats for a in ("--plan", f"{b.sysid}:{b.plan}")], "--stats-s", "0")
    monitors: list[Any] = []
    link = f"udpout:127.0.0.1:{local}"

    def step(name: str, proc: Any, timeout_s: float) -> bool:
        rc, out, err = finished(proc, timeout_s)
        if rc != 0:
            flight.failures.append(f"{name}: exit {rc}: {out[-1500:]} {err[-1500:]}")
        return rc == 0

    try:
        for b in boats:
            sim = ardupilot.start(b.lat_deg, b.lon_deg, speedup=1.0, instance=sitl_instance(),
                                  workdir=workdir / f"sitl-{b.name}", serial1=f"udpclient:127.0.0.1:{radio}",
                                  params={"SYSID_THISMAV": float(b.sysid), **RADIO_STREAMS})
            sitls.append(sim)
            drains.append(sim.serial0_client())  # the simulation runs once SERIAL0 has a client
        for b in boats:  # one after another, each by its sysid, read back and verified
            if not step(f"upload {b.name}", usvmission("upload", str(b.plan), "--connect", link, "--sysid", str(b.sysid),
                                                       "--set-params", "--timeout-s", "60"), 240):
                return flight
        if proxy is not None:  # MAVProxy has seen every boat by now; closed, it frees its core for the flight
            try:
                for b in boats:
                    proxy.wait_for(f"Detected vehicle {b.sysid}:1", timeout_s=60)
            except AssertionError as e:
                flight.failures.append(str(e))
            flight.mavproxy_text = proxy.text()
            proxy.close()
            proxy = None
            if flight.failures:
                return flight
        for b in boats:
            monitors.append(usvmission("monitor", "--connect", link, "--sysid", str(b.sysid), "--until-complete",
                                       "--plan", str(b.plan), "--track", str(workdir / f"{b.name}.geojson"),
                                       "--timeout-s", "60", "--stall-s", str(STALL_S)))
        # each monitor has read its boat's mission and keeps its record before any boat starts (as an operator
        # waits for the monitor to follow before starting): a monitor still reading the mission back while its
        # boat flew began following only after the end, under load in CI
        records = [b.plan.with_suffix(".progress.json") for b in boats]
        end = time.monotonic() + 120.0
        while not all(r.exists() for r in records) and time.monotonic() < end:
            if any(proc.poll() is not None for proc in monitors):
                break
            time.sleep(0.2)
        for b, proc, r in zip(boats, monitors, records):
            if not r.exists():
                said = finished(proc, 5)[2][-1500:] if proc.poll() is not None else ""
                flight.failures.append(f"monitor {b.name} kept no record within 120 s (exit {proc.poll()}) {said}")
        if flight.failures:
            return flight
        for b, drain in zip(boats, drains):  # sped up only now: booted, uploaded and followed at real speed
            drain.sendall(speed_up(b.sysid, speedup))
        def start(b: Boat) -> Any:
            return usvmission("start", "--connect", link, "--sysid", str(b.sysid), "--plan", str(b.plan),
                              "--timeout-s", "60")

        starts = [start(b) for b in boats]  # together: the plan's waits count from one moment
        for b, proc in zip(boats, starts):
            rc, out, err = finished(proc, 180)
            if rc != 0 and "LinkTimeout" in err:  # as an operator would: `start` once more
                flight.notes.append(f"start {b.name} again after: {err.strip()[-300:]}")
                rc, out, err = finished(start(b), 180)
            if rc != 0:
                flight.failures.append(f"start {b.name}: exit {rc}: {out[-1500:]} {err[-1500:]}")
        if flight.failures:
            return flight
        for b, proc in zip(boats, monitors):
            step(f"monitor {b.name}", proc, flight_timeout_s)
    finally:
        for proc in monitors:
            if proc.poll() is None:
                proc.kill()
        bridge.terminate()
        flight.bridge_err = finished(bridge, 10)[2]
        if proxy is not None:
            flight.mavproxy_text = proxy.text()
            proxy.close()
        flight.recorder.stop()
        for drain in drains:
            drain.close()
        for sim in sitls:
            sim.stop()
    return flight
