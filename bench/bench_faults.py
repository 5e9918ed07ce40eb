"""
Faults against the real ArduPilot Rover 4.6.2 SITL (issue 30), each as a user meets it on the command line: what
the command printed (its last line), its exit code, the track it kept and the seconds from the fault to its
verdict.

* kill: SIGKILL of the SITL 4 s into a 655-item upload over TCP at real speed (the upload takes ~28 s);
* reboot: a forced MAV_CMD_PREFLIGHT_REBOOT_SHUTDOWN mid-mission while ``monitor --until-complete --track``
  watches over TCP (speed-up 20);
* outage: a 25 s outage of the radio (a UDP relay on SITL's SERIAL1 dropping everything) while ``monitor``
  watches through it, with the default ``--silent-s 15`` and with ``--silent-s 40``;
* fence: a boat whose next waypoint lies 250 m outside its fence (Rover holds it at the edge), ``monitor``;
* arming: ``start`` with FENCE_ENABLE 1 but no fence uploaded (the vehicle refuses to arm);
* cold: ``start`` the moment a fresh SITL at real speed listens (its EKF and GPS take ~10 s).

    python bench/bench_faults.py [kill reboot outage fence arming cold]
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, cpu_note

SHARED_SITL = ROOT.parent / "shared" / "sitl" / "ardupilot-rover-4.6.2"
HOME = (21.83, 112.663)
PLAN = ROOT / "missions" / "paper" / "paper.plan"
FORCE_REBOOT = 20190226


def cli(*args: str) -> subprocess.Popen:  # type: ignore[type-arg]
    return subprocess.Popen([sys.executable, "-m", "usvmission", *args], cwd=ROOT, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def run(*args: str) -> subprocess.CompletedProcess:  # type: ignore[type-arg]
    return subprocess.run([sys.executable, "-m", "usvmission", *args], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)


def last_line(text: str) -> str:
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    return lines[-1] if lines else ""


def report(name: str, proc_rc: int, out: str, err: str, verdict_s: float, track: Path | None = None) -> None:
    kept = ""
    if track is not None and track.exists():
        n = len(json.loads(track.read_text())["features"][0]["geometry"]["coordinates"])
        kept = f", track {n} positions"
    said = "traceback!" if "Traceback" in err else last_line(err) or last_line(out)
    notes = [ln for ln in err.splitlines() if ln.startswith("warning: ")]
    print(f"\n[{name}] exit {proc_rc}, verdict {verdict_s:.1f} s after the fault{kept}")
    for note in notes[:4]:
        print(f"    {note[:200]}")
    print(f"    {said[:300]}")


def sitl(speedup: float, serial1: str | None = None):  # type: ignore[no-untyped-def]
    import os

    os.environ.setdefault("ARDUROVER", str(SHARED_SITL / "bin" / "ardurover"))
    sys.path.insert(0, str(ROOT))
    from usvmission.sim import ardupilot

    return ardupilot.start(*HOME, speedup=speedup, instance=95, workdir=Path(tempfile.mkdtemp()), serial1=serial1)


def kill() -> None:
    sys.path.insert(0, str(ROOT / "tests"))
    from sim.test_faults_ardupilot import big_plan  # type: ignore[import-not-found]

    plan = big_plan(Path(tempfile.mkdtemp()) / "big.plan")
    sim = sitl(1)
    try:
        proc = cli("upload", "--connect", sim.url, str(plan))
        time.sleep(4.0)
        t0 = time.monotonic()
        sim.process.send_signal(signal.SIGKILL)
        out, err = proc.communicate(timeout=120)
        report("kill mid-upload (TCP, 655 items)", proc.returncode, out, err, time.monotonic() - t0)
    finally:
        sim.stop()


def _flying(url: str, plan: Path = PLAN) -> None:
    for step in (["upload", "--connect", url, str(plan), "--set-params"], ["start", "--connect", url, "--plan", str(plan)]):
        done = run(*step)
        if done.returncode:
            sys.exit(f"bench: {step[0]} failed: {last_line(done.stderr)}")


def reboot() -> None:
    from usvmission.mission.mavenums import MavCmd
    from usvmission.vehicle.link import MavlinkLink

    sim = sitl(20)
    track = Path(tempfile.mkdtemp()) / "track.geojson"
    try:
        _flying(sim.url)
        mon = cli("monitor", "--connect", sim.url, "--until-complete", "--track", str(track))
        time.sleep(8.0)
        with MavlinkLink(f"tcp:127.0.0.1:{sim.port + 2}") as link:
            link.connect(timeout_s=10)
            t0 = time.monotonic()
            link.command(MavCmd.PREFLIGHT_REBOOT_SHUTDOWN, 1, 0, 0, 0, 0, FORCE_REBOOT)
        out, err = mon.communicate(timeout=180)
        report("reboot mid-monitor (TCP)", mon.returncode, out, err, time.monotonic() - t0, track)
    finally:
        sim.stop()


def outage() -> None:
    from usvmission.sim.relay import Loss, LossyRelay

    for silent in ("15", "40"):
        relay = LossyRelay(None, Loss(0.0, 0.0, 0.0), max_seconds=900)
        sim = sitl(5, serial1=f"udpclient:127.0.0.1:{relay.veh_sock.getsockname()[1]}")
        track = Path(tempfile.mkdtemp()) / "track.geojson"
        try:
            _flying(sim.url)
            mon = cli("monitor", "--connect", f"udpout:127.0.0.1:{relay.port}", "--until-complete", "--track",
                      str(track), "--silent-s", silent)
            time.sleep(10.0)
            t0 = time.monotonic()
            relay.loss = Loss(1.0, 0.0, 0.0)
            ended = None
            while time.monotonic() - t0 < 25.0:
                if ended is None and mon.poll() is not None:
                    ended = time.monotonic() - t0
                time.sleep(0.1)
            relay.loss = Loss(0.0, 0.0, 0.0)
            try:
                out, err = mon.communicate(timeout=60)
                rc = mon.returncode
                ended = ended if ended is not None else time.monotonic() - t0
            except subprocess.TimeoutExpired:  # still watching after the outage: what it should do
                mon.send_signal(signal.SIGINT)
                out, err = mon.communicate(timeout=30)
                rc = mon.returncode
                ended = time.monotonic() - t0
                err += "\n(rode out the outage: still watching 60 s after the link came back, stopped with Ctrl-C)"
            report(f"25 s radio outage (UDP), --silent-s {silent}", rc, out, err, ended, track)
        finally:
            sim.stop()
            relay.close()


def fence() -> None:
    import numpy as np

    from usvmission.geo import metric_frame
    from usvmission.mission.export import fence_items
    from usvmission.mission.fence import Fences
    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.items import Mission, renumber, waypoint
    from usvmission.mission.mavenums import MissionType

    frame = metric_frame(HOME[1], HOME[0])
    box = np.array([(-150.0, -150.0), (150.0, -150.0), (150.0, 150.0), (-150.0, 150.0)])
    lon, lat = frame.to_lonlat(box[:, 0], box[:, 1])
    pts = [waypoint(*HOME, 0.0, 5.0)]
    for north in (80.0, 400.0):  # the second 250 m outside the fence
        wlon, wlat = frame.to_lonlat(0.0, north)
        pts.append(waypoint(float(wlat), float(wlon), 0.0, 5.0))
    plan = Path(tempfile.mkdtemp()) / "fence.plan"
    write_plan(Mission(*HOME, renumber(pts, MissionType.MISSION), fence_items(Fences((np.column_stack([lon, lat]),), ()))), plan)
    plan.with_suffix(".param").write_text("FENCE_ENABLE,1\nFENCE_TYPE,4\nFENCE_ACTION,2\nWP_RADIUS,5\n")
    sim = sitl(20)
    track = plan.with_name("track.geojson")
    try:
        _flying(sim.url, plan)
        t0 = time.monotonic()
        mon = run("monitor", "--connect", sim.url, "--until-complete", "--track", str(track), "--stall-s", "30")
        report("held at the fence edge (next waypoint 250 m outside)", mon.returncode, mon.stdout, mon.stderr,
               time.monotonic() - t0, track)
    finally:
        sim.stop()


def arming() -> None:
    sim = sitl(20)
    try:
        run("upload", "--connect", sim.url, str(PLAN), "--no-fence", "--set-params")
        t0 = time.monotonic()
        done = run("start", "--connect", sim.url, "--plan", str(PLAN), "--ready-timeout-s", "40")
        report("start, FENCE_ENABLE 1 without a fence", done.returncode, done.stdout, done.stderr,
               time.monotonic() - t0)
    finally:
        sim.stop()


def cold() -> None:
    sim = sitl(1)
    try:
        t0 = time.monotonic()
        up = run("upload", "--connect", sim.url, str(PLAN), "--set-params")
        done = run("start", "--connect", sim.url, "--plan", str(PLAN))
        report("cold start at real speed (upload, then start)", done.returncode, up.stdout + done.stdout,
               done.stderr, time.monotonic() - t0)
    finally:
        sim.stop()


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    parts = sys.argv[1:] or ["kill", "reboot", "outage", "fence", "arming", "cold"]
    print(f"== faults against ArduPilot Rover 4.6.2 SITL, {cpu_note()} ==")
    for part in parts:
        {"kill": kill, "reboot": reboot, "outage": outage, "fence": fence, "arming": arming, "cold": cold}[part]()
