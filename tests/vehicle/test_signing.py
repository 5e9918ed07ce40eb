"""MAVLink 2 signing: a vehicle that requires signed packets ignores an unsigned GCS and serves a signed one."""

from __future__ import annotations

import pytest

from tests.simboat import start_boat
from usvmission.errors import LinkError, LinkTimeout
from usvmission.mission.items import MissionItem
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.vehicle.link import MavlinkLink, parse_signing_key
from usvmission.vehicle.protocol import TransferParams, upload

KEY = bytes(range(32))
ITEMS = (MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000),
         MissionItem(1, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=218310000, y=1126640000))


def test_unsigned_rejected_signed_accepted() -> None:
    vehicle, port = start_boat(signing_key=KEY)
    try:
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)  # the vehicle's heartbeats are signed; we accept those
            link.wait_ready()
            with pytest.raises(LinkTimeout):
                upload(link.port(), ITEMS, MissionType.MISSION, TransferParams(timeout_s=0.3, retries=2))
        assert len(vehicle.stored[MissionType.MISSION]) == 1
        with MavlinkLink(f"udpout:127.0.0.1:{port}", signing_key=KEY) as link:
            link.connect(timeout_s=5)
            link.wait_ready()
            assert upload(link.port(), ITEMS, MissionType.MISSION, TransferParams(timeout_s=0.3, retries=5))
        assert len(vehicle.stored[MissionType.MISSION]) == 2
    finally:
        vehicle.stop()


def test_signing_key_parsing(tmp_path) -> None:  # type: ignore[no-untyped-def]
    assert parse_signing_key(KEY.hex()) == KEY
    f = tmp_path / "k"
    f.write_bytes(KEY)
    assert parse_signing_key(str(f)) == KEY
    with pytest.raises(LinkError, match="32 bytes"):
        parse_signing_key("abcd")


def test_signing_survives_the_first_mavlink2_frame_of_a_fresh_process() -> None:
    """
    pymavlink swaps a connection's codec at the first MAVLink 2 frame a process hears (auto_mavlink_version), and
    the signing set on the old one went with it: a signed `usvmission upload` run alone accepted unsigned frames and
    sent unsigned ones, and the signed vehicle never answered it (the bridge's signed test failed run alone and
    passed in the whole suite, where an earlier test had switched the process). A fresh interpreter, as a user's.
    """
    import subprocess
    import sys

    code = """
import time
from usvmission.sim.demo import free_udp_port
from usvmission.vehicle.link import enable_signing, open_mavfile
port = free_udp_port()
vehicle = open_mavfile(f"udpin:127.0.0.1:{port}", 1, 1)
gcs = open_mavfile(f"udpout:127.0.0.1:{port}", 240, 190)
for conn in (vehicle, gcs):
    enable_signing(conn, bytes(range(32)))
gcs.mav.heartbeat_send(6, 8, 0, 0, 0)
beat = vehicle.recv_match(type="HEARTBEAT", blocking=True, timeout=5)
print(beat is not None and beat.get_signed(), vehicle.mav.signing.secret_key is not None)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert out.stdout.split() == ["True", "True"], out.stdout + out.stderr
