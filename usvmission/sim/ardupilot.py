"""
Start a real ArduPilot Rover SITL as a motorboat where the user has it.

Never builds, downloads or vendors ArduPilot: it looks for an ``ardurover``
binary named by ``$ARDUROVER`` or on PATH, and the default parameter files
``rover.parm`` and ``motorboat.parm`` in ``$ARDUPILOT_PARAMS`` (or beside the
binary's checkout, ``Tools/autotest/default_params``).
"""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from usvmission.errors import UsvMissionError
from usvmission.vehicle.link import close_stream


class ArduPilotNotFound(UsvMissionError):
    """No ardurover binary or parameter files."""


def find_binary() -> Path | None:
    """``$ARDUROVER`` or ``ardurover`` on PATH."""
    named = os.environ.get("ARDUROVER")
    if named:
        return Path(named) if Path(named).exists() else None
    found = shutil.which("ardurover")
    return Path(found) if found else None


def find_params(binary: Path) -> list[Path]:
    """rover.parm and motorboat.parm."""
    dirs = [Path(d) for d in (os.environ.get("ARDUPILOT_PARAMS"),) if d]
    for parent in binary.resolve().parents:
        dirs.append(parent / "Tools" / "autotest" / "default_params")
    for d in dirs:
        files = [d / "rover.parm", d / "motorboat.parm"]
        if all(f.exists() for f in files):
            return files
    raise ArduPilotNotFound("rover.parm and motorboat.parm not found: set ARDUPILOT_PARAMS to "
                            "ArduPilot's Tools/autotest/default_params")


@dataclass
class ArduPilotSitl:
    """A running ardurover process."""

    process: subprocess.Popen  # type: ignore[type-arg]
    url: str
    workdir: Path

    def stop(self) -> None:
        """Terminate cleanly; kill one that lingers (after an internal PANIC it hangs and only SIGKILL ends it)."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        try:
            self.process.wait(timeout=3)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait(timeout=5)

    def serial0_client(self) -> socket.socket:
        """
        A TCP client on SERIAL0 that reads and discards: the simulation starts only once SERIAL0 has a client,
        so a vehicle used only through another port (``serial1``) needs one. Close it when done.
        """
        sock = socket.create_connection(("127.0.0.1", self.port), timeout=10)

        def drain() -> None:
            try:
                while sock.recv(65536):
                    pass
            except OSError:
                pass

        threading.Thread(target=drain, daemon=True).start()
        return sock

    def output(self) -> str:
        """What the autopilot printed (its PANIC messages among them)."""
        log = self.workdir / "ardurover.log"
        return log.read_text(errors="replace") if log.exists() else ""

    @property
    def port(self) -> int:
        """Its SERIAL0 TCP port."""
        return int(self.url.rsplit(":", 1)[1])


def start(home_lat: float, home_lon: float, speedup: float = 1.0, instance: int = 0,
          workdir: Path | None = None, timeout_s: float = 30.0, serial1: str | None = None,
          params: dict[str, float] | None = None) -> ArduPilotSitl:
    """
    Start ``ardurover --model motorboat`` at a home position; wait until it listens on TCP 5760+10*instance.

    Every port it opens moves with ``instance`` (TCP 5760/5762/5763 and UDP 5501, plus 10 x instance), so
    instances side by side do not collide. ``serial1`` is SITL's ``--serial1`` (``udpclient:127.0.0.1:PORT``
    sends SERIAL1 to a GCS there). ``params`` are set at boot after the default files (``SYSID_THISMAV`` for
    one of several boats on a link), from ``usvmission.parm`` in ``workdir``. The autopilot's output goes to
    ``ardurover.log`` in ``workdir``.

    Raises
    ------
    ArduPilotNotFound
        No binary or parameter files.
    """
    binary = find_binary()
    if binary is None:
        raise ArduPilotNotFound("no ardurover binary: put it on PATH or set ARDUROVER (usvmission never downloads ArduPilot)")
    wd = workdir or Path.cwd() / "sitl-run"
    wd.mkdir(parents=True, exist_ok=True)
    port = 5760 + 10 * instance
    defaults = [str(p) for p in find_params(binary)]
    if params:
        own = wd / "usvmission.parm"
        own.write_text("".join(f"{name} {value:g}\n" for name, value in params.items()))
        defaults.append(str(own))
    cmd = [str(binary), "-w", "--model", "motorboat", "--home", f"{home_lat},{home_lon},0,0",
           "--defaults", ",".join(defaults), f"-I{instance}", "--speedup", str(speedup)]
    if serial1:
        cmd += ["--serial1", serial1]
    with open(wd / "ardurover.log", "wb") as log:
        proc = subprocess.Popen(cmd, cwd=wd, stdout=log, stderr=subprocess.STDOUT)
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if proc.poll() is not None:
            raise ArduPilotNotFound(f"ardurover exited with status {proc.returncode}")
        probe = socket.socket()
        probe.settimeout(0.5)
        if probe.connect_ex(("127.0.0.1", port)) == 0:
            close_stream(probe)  # not reset: see close_stream
            return ArduPilotSitl(proc, f"tcp:127.0.0.1:{port}", wd)
        probe.close()
        time.sleep(0.3)
    proc.kill()
    raise ArduPilotNotFound(f"ardurover did not listen on TCP {port} within {timeout_s:g} s")
