"""
A real second ground station: MAVProxy (from PyPI) and usvmission share one real ArduPilot SITL through
``usvmission bridge``. MAVProxy's ``wp load`` of our ``.waypoints`` is what usvmission downloads; usvmission's upload
is what MAVProxy's ``wp list`` reads back; both keep their heartbeats and see each other's parameter changes.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from tests.conftest import ROOT, ardurover, sitl_instance
from usvmission.sim.demo import free_udp_port

pytestmark = [pytest.mark.sitl, pytest.mark.ardupilot]

PAPER_WAYPOINTS = ROOT / "missions" / "paper" / "paper.waypoints"


class MavProxy:
    """MAVProxy as a user runs it, typing commands on its console (stdin), its console output in a file."""

    def __init__(self, url: str, workdir: Path) -> None:
        exe = shutil.which("mavproxy.py", path=str(Path(sys.executable).parent))
        if exe is None:
            pytest.fail("mavproxy.py is missing: MAVProxy is a dev dependency (pip install -e '.[dev]')")
        self.log = workdir / "mavproxy.txt"
        self.workdir = workdir
        self.out = open(self.log, "w")
        self.proc = subprocess.Popen([exe, f"--master={url}", f"--state-basedir={workdir}", "--nowait"],
                                     stdin=subprocess.PIPE, stdout=self.out, stderr=subprocess.STDOUT, cwd=workdir,
                                     text=True)

    def text(self) -> str:
        return self.log.read_text(errors="replace")

    def send(self, line: str) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write(line + "\n")
        self.proc.stdin.flush()

    def wait_for(self, words: str, timeout_s: float = 30.0, after: int = 0) -> str:
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            text = self.text()
            if words in text[after:]:
                return text
            time.sleep(0.2)
        raise AssertionError(f"MAVProxy never printed {words!r}; it printed: ...{self.text()[-1500:]}")

    def wait_for_pattern(self, pattern: str, timeout_s: float = 30.0, after: int = 0) -> str:
        """The console's text once ``pattern`` (a regular expression) is in it after ``after``."""
        end = time.monotonic() + timeout_s
        while time.monotonic() < end:
            text = self.text()
            if re.search(pattern, text[after:]):
                return text
            time.sleep(0.2)
        raise AssertionError(f"MAVProxy never printed {pattern!r}; it printed: ...{self.text()[-1500:]}")

    def close(self) -> None:
        try:
            self.send("exit")
            self.proc.wait(timeout=5)
        except (OSError, subprocess.TimeoutExpired):
            self.proc.kill()
            self.proc.wait(timeout=5)
        self.out.close()


def wpl_points(path: Path) -> list[tuple[int, float, float]]:
    """(command, lat, lon) of each item after home in a WPL 110 file."""
    rows = [line.split() for line in path.read_text().splitlines()[1:] if line.strip()]
    return [(int(r[3]), round(float(r[8]), 6), round(float(r[9]), 6)) for r in rows if int(r[0]) > 0]


def test_mavproxy_and_usvmission_share_the_real_vehicle_through_the_bridge(tmp_path: Path) -> None:
    ardurover()
    from usvmission.cli.main import main
    from usvmission.mission.files import read_mission_file
    from usvmission.sim import ardupilot

    # At speed-up 1: the vehicle's upload timeout (8 s without an item) runs on the simulation's clock and MAVProxy
    # answers on the wall's, so at speed-up 10 a MAVProxy held up for 0.8 s on a loaded machine lost its upload
    # ("Mission upload timeout", seen in CI) where a real boat would have waited 8 s.
    sim = ardupilot.start(21.83, 112.663, speedup=1, instance=sitl_instance(), workdir=Path(tempfile.mkdtemp()))
    gcs_port, local_port = free_udp_port(), free_udp_port()
    bridge = subprocess.Popen([sys.executable, "-m", "usvmission", "bridge", "--connect", sim.url,
                               "--out", f"udpout:127.0.0.1:{gcs_port}", "--local", f"udpin:127.0.0.1:{local_port}"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
    mp = MavProxy(f"udpin:127.0.0.1:{gcs_port}", tmp_path)
    ours = f"udpout:127.0.0.1:{local_port}"
    try:
        mp.wait_for("online system 1", 60)
        # MAVProxy has fetched the vehicle's parameters through the bridge ("Received 1283 parameters (ftp)"), and
        # the vehicle has booted (out of INITIALISING: at speed-up 1 MAVProxy fetches them while it boots)
        mp.wait_for_pattern(r"Received \d+ parameters", 120)
        mp.wait_for("Mode MANUAL", 120)
        # 1. MAVProxy uploads our .waypoints; usvmission downloads exactly that. A vehicle still booting refuses
        #    it ("Only 0 items are supported", NO_SPACE: mavlink-facts 7.1), as it refused MAVProxy in CI when the
        #    test loaded it as soon as the parameters came: loaded again, as its operator would
        for _ in range(10):
            mark = len(mp.text())
            mp.send(f"wp load {PAPER_WAYPOINTS}")
            said = mp.wait_for_pattern("Sent all|NO_SPACE", 60, after=mark)
            if "Sent all" in said[mark:]:
                break
            time.sleep(3.0)
        else:
            raise AssertionError("the vehicle refused MAVProxy's upload ten times with NO_SPACE")
        got = tmp_path / "got.plan"
        assert main(["download", "--connect", ours, "-o", str(got)]) == 0
        downloaded = read_mission_file(got)
        expected = read_mission_file(PAPER_WAYPOINTS)
        assert [(int(i.command), round(i.lat_deg, 6), round(i.lon_deg, 6)) for i in downloaded.items[1:]] == \
               [(int(i.command), round(i.lat_deg, 6), round(i.lon_deg, 6)) for i in expected.items[1:]]
        # 2. usvmission uploads another mission (the paper's first five legs) with its parameters;
        #    MAVProxy's wp list reads back exactly ours, and sees WP_RADIUS as we set it
        shorter = tmp_path / "short.waypoints"
        lines = PAPER_WAYPOINTS.read_text().splitlines()
        shorter.write_text("\n".join(lines[:8]) + "\n")
        shutil.copy(PAPER_WAYPOINTS.with_suffix(".param"), shorter.with_suffix(".param"))
        assert main(["upload", "--connect", ours, str(shorter), "--set-params"]) == 0
        mark = len(mp.text())
        mp.send("wp list")
        mp.wait_for("Saved waypoints", 60, after=mark)
        listed = mp.workdir / "way.txt"
        assert wpl_points(listed) == wpl_points(shorter)
        mark = len(mp.text())
        mp.send("param show WP_RADIUS")
        text = mp.wait_for("WP_RADIUS", 20, after=mark)
        assert "WP_RADIUS        10.0" in text[mark:] or "WP_RADIUS 10" in text[mark:]
        # 3. both links stayed up: MAVProxy never lost the vehicle, usvmission still hears it
        assert "link 1 down" not in mp.text() and "no link" not in mp.text().lower()
        assert main(["download", "--connect", ours, "-o", str(tmp_path / "again.plan")]) == 0
    finally:
        mp.close()
        bridge.terminate()
        bridge.wait(timeout=10)
        sim.stop()
