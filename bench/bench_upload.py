"""
Upload benchmark (issues 6 and 14): 50- and 650-item missions (home included) to the simulated ArduPilot-like
boat (its own process; boot in CALIBRATING, MISSION_CURRENT and STATUSTEXT streams at ~10 Hz), over a clean
loopback link and through the lossy relay (20 % of datagrams dropped each way, 5 % duplicated, 5 %
reordered), with our protocol and with MAVSDK's MissionRaw upload of the same items, both with default
settings, in the same run. Every upload is read back and compared (ours: upload_and_verify; MAVSDK: our
read-back after its upload). Lossy runs use ``--seeds`` relay seeds (default 20) and print the median and
the worst time and how many verified.

    python bench/bench_upload.py [--seeds N] [--sizes 50,650]
    python bench/bench_upload.py --paper [--seeds N]

``--paper`` uploads the committed paper mission (fence, mission and rally) to the simulated boat and to the real
ArduPilot Rover 4.6.2 SITL (``$ARDUROVER``, else ../shared/sitl): clean over each one's own port, and lossy through
the relay (for the SITL on its ``--serial1 udpclient`` UDP output, as a telemetry radio), ``--seeds`` seeds each,
verified count, median and worst, and the ratio of the SITL's median to the simulated boat's.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, cpu_note

from usvmission.errors import UsvMissionError
from usvmission.mission.items import Mission, MissionItem, renumber
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.sim.demo import free_udp_port
from usvmission.sim.relay import Loss, LossyRelay
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.transfer import upload_and_verify, verify_stored


def mission(n: int) -> Mission:
    items = [MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000)]
    items += [MissionItem(0, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, param2=10.0,
                          x=218300000 + 100 * k, y=1126630000 + 37 * k) for k in range(1, n)]
    return Mission(21.83, 112.663, renumber(items, MissionType.MISSION))


class Vehicle:
    """The simulated boat in its own process, as a real vehicle would be, optionally behind the lossy relay."""

    def __init__(self, lossy: bool, seed: int) -> None:
        self.port = free_udp_port()
        self.proc = subprocess.Popen([sys.executable, "-m", "usvmission", "sim", "--home", "21.83,112.663",
                                      "--connect", f"udpin:127.0.0.1:{self.port}"], stdout=subprocess.DEVNULL, cwd=ROOT)
        time.sleep(1.0)
        self.relay = LossyRelay(self.port, Loss(0.2, 0.05, 0.05), seed=seed, max_seconds=1800) if lossy else None
        self.url = f"udpout:127.0.0.1:{self.relay.port if self.relay else self.port}"

    def close(self) -> None:
        self.proc.terminate()
        self.proc.wait()
        if self.relay:
            self.relay.close()


def run_ours(m: Mission, lossy: bool, seed: int) -> tuple[float, str]:
    v = Vehicle(lossy, seed)
    try:
        with MavlinkLink(v.url) as link:
            link.connect(20)
            link.wait_ready()  # the booting vehicle's second, outside the timing (as for MAVSDK below)
            t0 = time.perf_counter()
            try:
                upload_and_verify(link.port(), m, fence=False, rally=False, readiness=link)
                return time.perf_counter() - t0, "verified"
            except UsvMissionError as exc:
                return time.perf_counter() - t0, f"failed: {exc}"[:70]
    finally:
        v.close()


class Sitl:
    """The real ArduPilot Rover SITL, optionally behind the lossy relay on its SERIAL1 UDP output."""

    def __init__(self, lossy: bool, seed: int) -> None:
        from usvmission.sim import ardupilot

        self.relay = LossyRelay(None, Loss(0.2, 0.05, 0.05), seed=seed, max_seconds=1800) if lossy else None
        serial1 = f"udpclient:127.0.0.1:{self.relay.veh_sock.getsockname()[1]}" if self.relay else None
        self.sim = ardupilot.start(21.83, 112.663, speedup=1, instance=1 + seed % 20,
                                   workdir=Path(tempfile.mkdtemp()), serial1=serial1)
        self.primary = self.sim.serial0_client() if self.relay else None  # the simulation waits for SERIAL0
        self.url = f"udpout:127.0.0.1:{self.relay.port}" if self.relay else self.sim.url

    def close(self) -> None:
        if self.primary:
            self.primary.close()
        self.sim.stop()
        if self.relay:
            self.relay.close()


def run_paper(vehicle: str, lossy: bool, seed: int) -> tuple[float, str]:
    """Upload + verify the committed paper mission (fence, mission, rally) to one vehicle; (seconds, outcome)."""
    from usvmission.mission.files import read_mission_file

    m = read_mission_file(ROOT / "missions" / "paper" / "paper.plan")
    v: Vehicle | Sitl = Sitl(lossy, seed) if vehicle == "sitl" else Vehicle(lossy, seed)
    try:
        with MavlinkLink(v.url) as link:
            link.connect(30)
            link.wait_ready(60)
            t0 = time.perf_counter()
            try:
                upload_and_verify(link.port(), m, readiness=link)
                return time.perf_counter() - t0, "verified"
            except UsvMissionError as exc:
                return time.perf_counter() - t0, f"failed: {exc}"[:90]
    finally:
        v.close()


def paper(seeds: int, clean_runs: int) -> None:
    if not os.environ.get("ARDUROVER"):
        shared = ROOT.parent / "shared" / "sitl" / "ardupilot-rover-4.6.2" / "bin" / "ardurover"
        if not shared.exists():
            raise SystemExit("no ardurover: set ARDUROVER or put the SITL in ../shared/sitl")
        os.environ["ARDUROVER"] = str(shared)
    print(f"bench_upload --paper: the committed paper mission (fence, mission, rally), ours with default settings, "
          f"{cpu_note()}")
    for lossy in (False, True):
        runs = seeds if lossy else clean_runs
        link = "20 % loss" if lossy else "clean"
        medians = {}
        for vehicle in ("sim", "sitl"):
            got = [run_paper(vehicle, lossy, seed) for seed in range(runs)]
            medians[vehicle] = statistics.median(t for t, _ in got)
            name = "real ArduPilot SITL" if vehicle == "sitl" else "simulated boat"
            print(f"  {link:>9}, {name:>20}: {summary(got)}", flush=True)
        print(f"  {link:>9}: median real SITL / simulated boat {medians['sitl'] / medians['sim']:.2f}", flush=True)


def run_mavsdk(m: Mission, lossy: bool, seed: int) -> tuple[float, str]:
    from usvmission.vehicle.mavsdk_backend import MavsdkUploader

    v = Vehicle(lossy, seed)
    up = None
    try:
        with MavlinkLink(v.url) as link:  # MAVSDK would upload into the booting vehicle and get NO_SPACE
            link.connect(20)
            link.wait_ready()
        up = MavsdkUploader(v.url)
        t0 = time.perf_counter()
        try:
            up.upload(m, fence=False, rally=False)
            elapsed = time.perf_counter() - t0
        except UsvMissionError as exc:
            return time.perf_counter() - t0, f"failed: {exc}"[:70]
        up.close()
        up = None
        with MavlinkLink(v.url) as link:
            link.connect(20)
            try:
                verify_stored(link.port(), m, fence=False, rally=False)
                return elapsed, "verified"
            except UsvMissionError as exc:
                return elapsed, f"read-back failed: {exc}"[:70]
    finally:
        if up:
            up.close()
        v.close()


def summary(runs: list[tuple[float, str]]) -> str:
    ok = [t for t, s in runs if s == "verified"]
    times = [t for t, _ in runs]
    failed = [s for _, s in runs if s != "verified"]
    text = f"{len(ok)}/{len(runs)} verified, median {statistics.median(times):7.2f} s, worst {max(times):7.2f} s"
    return text + (f"  e.g. {failed[0]}" if failed else "")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20, help="relay seeds per lossy case (default 20)")
    ap.add_argument("--sizes", default="50,650")
    ap.add_argument("--clean-runs", type=int, default=3)
    ap.add_argument("--paper", action="store_true", help="the paper mission on the simulated boat and the real SITL")
    args = ap.parse_args()
    if args.paper:
        paper(args.seeds, args.clean_runs)
        return
    print(f"bench_upload: simulated ArduPilot-like boat in its own process on loopback, default settings, {cpu_note()}")
    for n in (int(s) for s in args.sizes.split(",")):
        m = mission(n)
        for lossy in (False, True):
            runs = args.seeds if lossy else args.clean_runs
            link = "20 % loss" if lossy else "clean"
            ours = [run_ours(m, lossy, seed) for seed in range(runs)]
            theirs = [run_mavsdk(m, lossy, seed) for seed in range(runs)]
            ratio = statistics.median(t for t, _ in theirs) / statistics.median(t for t, _ in ours)
            print(f"{n:>4} items, {link:>9}: ours (upload+verify) {summary(ours)}", flush=True)
            print(f"{'':>4}        {'':>9}  MAVSDK (upload only)  {summary(theirs)}  median ratio MAVSDK/ours {ratio:.2f}",
                  flush=True)


if __name__ == "__main__":
    main()
