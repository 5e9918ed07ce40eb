"""
Upload benchmark (issue 6): 50- and 650-item missions (home included) to the simulated ArduPilot-like
boat, over a clean loopback link and through the lossy relay (20 % drops, some duplicates and
reordering), with our protocol and with MAVSDK's MissionRaw upload of the same items, in the same run.
"""

from __future__ import annotations

import subprocess
import sys
import time

from common import ROOT, cpu_note

from usvmission.mission.items import Mission, MissionItem, renumber
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.sim.demo import free_udp_port
from usvmission.sim.relay import Loss, LossyRelay
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.protocol import TransferParams, download, upload


def mission(n: int) -> Mission:
    items = [MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000)]
    items += [MissionItem(0, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, param2=10.0,
                          x=218300000 + 100 * k, y=1126630000 + 37 * k) for k in range(1, n)]
    return Mission(21.83, 112.663, renumber(items, MissionType.MISSION))


def start_vehicle() -> tuple[subprocess.Popen, int]:  # type: ignore[type-arg]
    """The simulated boat in its own process, as a real vehicle would be."""
    port = free_udp_port()
    proc = subprocess.Popen([sys.executable, "-m", "usvmission.cli.main", "sim", "--home", "21.83,112.663",
                             "--connect", f"udpin:127.0.0.1:{port}"], stdout=subprocess.DEVNULL, cwd=ROOT)
    time.sleep(1.5)
    return proc, port


def stored(port: int) -> int:
    with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
        link.connect(10)
        return len(download(link.port(), MissionType.MISSION))


def run_ours(m: Mission, lossy: bool) -> tuple[float, float, str]:
    v, port = start_vehicle()
    relay = LossyRelay(port, Loss(0.2, 0.05, 0.05), seed=11, max_seconds=900) if lossy else None
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{relay.port if relay else port}") as link:
            link.connect(10)
            params = TransferParams(timeout_s=0.1 if lossy else 1.5, retries=30, restarts=3)
            t0 = time.perf_counter()
            upload(link.port(), m.items, MissionType.MISSION, params)
            t_up = time.perf_counter() - t0
            got = download(link.port(), MissionType.MISSION, params)
            t_down = time.perf_counter() - t0 - t_up
        ok = len(got) == len(m.items) and all(a.x == b.x and a.y == b.y for a, b in zip(m.items[1:], got[1:]))
        return t_up, t_down, "verified" if ok else "MISMATCH"
    finally:
        v.terminate()
        v.wait()
        if relay:
            relay.close()


def run_mavsdk(m: Mission, lossy: bool) -> tuple[float, str]:
    from usvmission.errors import UsvMissionError
    from usvmission.vehicle.mavsdk_backend import MavsdkUploader

    v, port = start_vehicle()
    relay = LossyRelay(port, Loss(0.2, 0.05, 0.05), seed=11, max_seconds=900) if lossy else None
    up = None
    try:
        up = MavsdkUploader(f"udpout:127.0.0.1:{relay.port if relay else port}")
        t0 = time.perf_counter()
        try:
            up.upload(m, fence=False, rally=False)
            elapsed = time.perf_counter() - t0
            status = "ok" if stored(port) == len(m.items) else "incomplete"
            return elapsed, status
        except UsvMissionError as exc:
            status = f"failed: {exc}"[:60]
        return time.perf_counter() - t0, status
    finally:
        if up:
            up.close()
        v.terminate()
        v.wait()
        if relay:
            relay.close()


def main() -> None:
    print(f"bench_upload: simulated ArduPilot-like boat in its own process on loopback, {cpu_note()}")
    print(f"{'items':>6} {'link':>6} | {'ours up s':>9} {'read-back s':>11} {'':>9} | {'MAVSDK up s':>11} {'ratio':>6}  MAVSDK result")
    for n in (50, 650):
        for lossy in (False, True):
            m = mission(n)
            t_up, t_down, status = run_ours(m, lossy)
            t_mv, mv_status = run_mavsdk(m, lossy)
            ratio = f"{t_mv / t_up:.2f}" if mv_status == "ok" else "-"
            print(f"{n:>6} {'lossy' if lossy else 'clean':>6} | {t_up:>9.2f} {t_down:>11.2f} {status:>9} | {t_mv:>11.2f} {ratio:>6}  {mv_status}")
    print("(ratio = MAVSDK upload time / ours; lossy = 20 % of datagrams dropped, 5 % duplicated, 5 % reordered)")


if __name__ == "__main__":
    main()
