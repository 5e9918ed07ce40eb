"""Two boats on one link (one radio): every vehicle command reaches the one named by --sysid, or refuses."""

from __future__ import annotations

import select
import socket
import threading
from collections.abc import Iterator
from pathlib import Path

import pytest

from tests.conftest import ROOT
from usvmission.cli.main import main
from usvmission.mission.mavenums import MissionType
from usvmission.sim.demo import free_udp_port
from usvmission.sim.vehicle import SimConfig, SimVehicle

PLAN = ROOT / "missions" / "paper" / "paper.plan"


class Radio:
    """A shared channel: what the ground station sends reaches every boat, what any boat sends reaches it."""

    def __init__(self, boat_ports: list[int]) -> None:
        self.gcs_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.gcs_side.bind(("127.0.0.1", 0))
        self.port = self.gcs_side.getsockname()[1]
        self.boat_side = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.boat_side.bind(("127.0.0.1", 0))
        self.boats = [("127.0.0.1", p) for p in boat_ports]
        self.gcs: tuple[str, int] | None = None
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self) -> None:
        while not self.stop.is_set():
            ready, _, _ = select.select([self.gcs_side, self.boat_side], [], [], 0.1)
            for sock in ready:
                data, addr = sock.recvfrom(65536)
                if sock is self.gcs_side:
                    self.gcs = addr
                    for boat in self.boats:
                        self.boat_side.sendto(data, boat)
                elif self.gcs is not None:
                    self.gcs_side.sendto(data, self.gcs)

    def close(self) -> None:
        self.stop.set()
        self.thread.join(timeout=2)
        self.gcs_side.close()
        self.boat_side.close()


@pytest.fixture()
def two_boats() -> Iterator[tuple[str, dict[int, SimVehicle]]]:
    boats: dict[int, SimVehicle] = {}
    for sysid in (1, 2):
        port = free_udp_port()
        boats[sysid] = SimVehicle(SimConfig(21.83, 112.663, connect=f"udpin:127.0.0.1:{port}", sysid=sysid,
                                            speedup=5)).start()
        boats[sysid].cfg_port = port  # type: ignore[attr-defined]
    radio = Radio([b.cfg_port for b in boats.values()])  # type: ignore[attr-defined]
    try:
        yield f"udpout:127.0.0.1:{radio.port}", boats
    finally:
        radio.close()
        for b in boats.values():
            b.stop()


def _mission_size(boat: SimVehicle) -> int:
    return len(boat.stored[MissionType.MISSION])


def test_upload_without_sysid_refuses_when_two_boats_answer(two_boats, capsys) -> None:  # type: ignore[no-untyped-def]
    url, boats = two_boats
    assert main(["upload", "--connect", url, str(PLAN), "--no-fence", "--no-rally"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "system ids 1, 2" in err[0] and "--sysid" in err[0], err


def test_upload_with_sysid_reaches_that_boat_only(two_boats, capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    url, boats = two_boats
    assert main(["upload", "--connect", url, str(PLAN), "--sysid", "2"]) == 0, capsys.readouterr().err
    assert _mission_size(boats[2]) > 10
    assert _mission_size(boats[1]) == 1  # home only: the other boat got nothing
    assert main(["download", "--connect", url, "--sysid", "2", "-o", str(tmp_path / "got.plan")]) == 0
    assert main(["download", "--connect", url, "--sysid", "1", "-o", str(tmp_path / "none.plan")]) == 0
    out = capsys.readouterr().out
    assert f"{_mission_size(boats[2])} mission" in out and "1 mission" in out


def test_start_never_arms_a_boat_it_cannot_tell_apart(two_boats, capsys) -> None:  # type: ignore[no-untyped-def]
    url, boats = two_boats
    assert main(["upload", "--connect", url, str(PLAN), "--sysid", "1"]) == 0
    capsys.readouterr()
    assert main(["start", "--connect", url, "--start-margin-m", "1e6"]) == 1
    err = capsys.readouterr().err
    assert "--sysid" in err and not boats[1].armed and not boats[2].armed


def test_a_sysid_nobody_has_names_those_that_answer(two_boats, capsys) -> None:  # type: ignore[no-untyped-def]
    url, _ = two_boats
    assert main(["download", "--connect", url, "--sysid", "3", "--timeout-s", "3", "-o", "/dev/null"]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "no vehicle of system id 3" in err and "--sysid" in err, err
