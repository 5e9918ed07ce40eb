"""Uploads to MAVSDK's MissionRawServer (an independent vehicle side) over UDP loopback, clean and lossy."""

from __future__ import annotations

import pytest

from tests.conftest import ROOT
from usvmission.mission.export import mission_from_plan
from usvmission.mission.items import MissionParams
from usvmission.mission.mavenums import MissionType
from usvmission.planner import plan
from usvmission.spec import load_spec
from usvmission.vehicle.link import MavlinkLink
from usvmission.vehicle.transfer import upload_and_verify


@pytest.fixture(scope="module")
def mission():  # type: ignore[no-untyped-def]
    return mission_from_plan(plan(load_spec(ROOT / "missions" / "paper.toml")), MissionParams())[0]


def received_equal(peers, mission) -> None:  # type: ignore[no-untyped-def]
    import time

    by_type: dict[int, list] = {}  # type: ignore[type-arg]
    end = time.monotonic() + 15  # under loss a transfer may fail and be retried: wait for a success of each type
    n = 3
    while time.monotonic() < end and set(by_type) != {0, 1, 2}:
        got = peers.wait_missions(n, timeout_s=max(end - time.monotonic(), 0.1))
        for result, plan_items in got:  # the last successful plan of each type is what the vehicle holds
            if result.name == "SUCCESS" and plan_items:
                by_type[int(plan_items[0].mission_type)] = plan_items
        n = len(got) + 1
    assert set(by_type) == {0, 1, 2}
    for mtype, ours in ((0, mission.items), (1, mission.fence), (2, mission.rally)):
        theirs = by_type[mtype]
        assert len(theirs) == len(ours)
        for a, b in zip(ours, theirs):
            assert (int(a.command), int(a.frame), a.x, a.y, a.seq) == (b.command, b.frame, b.x, b.y, b.seq)
            for k in (1, 2, 3):
                assert getattr(a, f"param{k}") == pytest.approx(getattr(b, f"param{k}"))


def test_upload_to_mavsdk_server(mission) -> None:  # type: ignore[no-untyped-def]
    """MAVSDK's vehicle side receives exactly the exported mission, fence and rally items; read-back verifies."""
    from tests.mavsdk_peer import MavsdkPeers

    peers = MavsdkPeers(with_gcs=False)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{peers.port}") as link:
            link.connect(timeout_s=10)
            report = upload_and_verify(link.port(), mission)
        assert report.verified and report.counts == {"mission": len(mission.items), "fence": len(mission.fence), "rally": 1}
        received_equal(peers, mission)
    finally:
        peers.close()


LOSS = dict(drop=0.2, duplicate=0.05, reorder=0.05)
SEEDS = (0, 1, 2)


def each_seed_at_once(upload, mission) -> None:  # type: ignore[no-untyped-def]
    """
    ``upload(mission, seed)`` for every seed at once, each on its own thread with its own vehicle and relay (a lossy
    transfer mostly waits on timeouts: one after another, the three took 2.3 minutes of a test run); any failure is
    raised, naming its seed.
    """
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(len(SEEDS)) as pool:
        futures = {seed: pool.submit(upload, mission, seed) for seed in SEEDS}
    for seed, future in futures.items():
        if (error := future.exception()) is not None:
            raise AssertionError(f"seed {seed}: {error!r}") from error


def upload_to_mavsdk_through_lossy_relay(mission, seed: int) -> None:  # type: ignore[no-untyped-def]
    from tests.mavsdk_peer import MavsdkPeers
    from usvmission.sim.relay import Loss, LossyRelay

    peers = MavsdkPeers(with_gcs=False)
    relay = LossyRelay(peers.port, Loss(**LOSS), seed=seed, max_seconds=400)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{relay.port}") as link:
            link.connect(timeout_s=20)
            report = upload_and_verify(link.port(), mission, readiness=link)
        assert report.verified
        assert relay.stats["dropped"] > 0 and relay.stats["duplicated"] > 0 and relay.stats["reordered"] > 0
        received_equal(peers, mission)
    finally:
        relay.close()
        peers.close()


def test_upload_to_mavsdk_server_through_lossy_relay(mission) -> None:  # type: ignore[no-untyped-def]
    """Default settings, the paper's whole mission, through a relay that drops 20 %, duplicates and reorders: verified,
    for three seeds of the loss at once."""
    each_seed_at_once(upload_to_mavsdk_through_lossy_relay, mission)


def upload_to_simulated_boat_through_lossy_relay(mission, seed: int) -> None:  # type: ignore[no-untyped-def]
    from tests.simboat import start_boat
    from usvmission.sim.relay import Loss, LossyRelay

    vehicle, port = start_boat()
    relay = LossyRelay(port, Loss(**LOSS), seed=seed, max_seconds=400)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{relay.port}") as link:
            link.connect(timeout_s=20)
            report = upload_and_verify(link.port(), mission, readiness=link)
        assert report.verified and report.counts == {"fence": len(mission.fence), "mission": len(mission.items), "rally": 1}
        stored = vehicle.stored[MissionType.MISSION]
        assert [(it.x, it.y) for it in stored[1:]] == [(it.x, it.y) for it in mission.items[1:]]
        assert relay.stats["dropped"] > 0
    finally:
        relay.close()
        vehicle.stop()


def test_upload_to_simulated_boat_through_lossy_relay(mission) -> None:  # type: ignore[no-untyped-def]
    """The same to the simulated ArduPilot boat, booting and streaming MISSION_CURRENT/STATUSTEXT at 10 Hz."""
    each_seed_at_once(upload_to_simulated_boat_through_lossy_relay, mission)
