"""The simulated boat fails the way ArduPilot Rover does (mavlink-facts.md section 7)."""

from __future__ import annotations

import time

import pytest

from tests.simboat import raw_gcs, start_boat, wait
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionResult, MissionType


@pytest.fixture()
def boat():  # type: ignore[no-untyped-def]
    vehicle, port = start_boat()
    yield vehicle, port
    vehicle.stop()


def send_item(conn, seq: int, cmd: int = 16, frame: int = 6, mtype: int = 0, p1: float = 0, count: int = 0) -> None:  # type: ignore[no-untyped-def]
    conn.mav.mission_item_int_send(1, 1, seq, frame, cmd, 0, 1, p1 or float(count), 10, 0,
                                   float("nan") if cmd == 16 else 0.0,
                                   218300000 + seq, 1126630000 + seq, 0, mtype)


def test_upload_asks_with_mission_request_40_and_reads_back_normalised(boat) -> None:  # type: ignore[no-untyped-def]
    """Items are requested with MISSION_REQUEST (40); read-back: real home at 0, non-INT frames, param2-4 zeroed."""
    _, port = boat
    gcs = raw_gcs(port)
    gcs.mav.mission_count_send(1, 1, 3, 0)
    for seq in range(3):
        req = wait(gcs, ["MISSION_REQUEST", "MISSION_REQUEST_INT"])
        assert req.get_type() == "MISSION_REQUEST" and req.seq == seq
        send_item(gcs, seq)
    ack = wait(gcs, "MISSION_ACK")
    assert ack.type == MissionResult.ACCEPTED
    gcs.mav.mission_request_int_send(1, 1, 0, 0)
    home = wait(gcs, "MISSION_ITEM_INT")
    assert home.frame == MavFrame.GLOBAL and (home.x, home.y) == (218300000, 1126630000)
    gcs.mav.mission_request_int_send(1, 1, 2, 0)
    item = wait(gcs, "MISSION_ITEM_INT")
    assert item.frame == MavFrame.GLOBAL_RELATIVE_ALT and item.param2 == 0 and item.param4 == 0
    assert (item.x, item.y) == (218300002, 1126630002)


def test_wrong_seq_gets_invalid_sequence_and_goes_on(boat) -> None:  # type: ignore[no-untyped-def]
    """A wrong-seq item is NACKed INVALID_SEQUENCE and the same seq is requested again."""
    _, port = boat
    gcs = raw_gcs(port)
    gcs.mav.mission_count_send(1, 1, 2, 0)
    assert wait(gcs, "MISSION_REQUEST").seq == 0
    send_item(gcs, 1)
    assert wait(gcs, "MISSION_ACK").type == MissionResult.INVALID_SEQUENCE
    assert wait(gcs, "MISSION_REQUEST").seq == 0
    send_item(gcs, 0)
    assert wait(gcs, "MISSION_REQUEST").seq == 1
    send_item(gcs, 1)
    assert wait(gcs, "MISSION_ACK").type == MissionResult.ACCEPTED


def test_too_many_items(boat) -> None:  # type: ignore[no-untyped-def]
    """A count over 655 gets NO_SPACE and "Only 655 items are supported"."""
    _, port = boat
    gcs = raw_gcs(port)
    gcs.mav.mission_count_send(1, 1, 60000, 0)
    msgs = [wait(gcs, ["STATUSTEXT", "MISSION_ACK"]) for _ in range(2)]
    kinds = {m.get_type(): m for m in msgs if m is not None}
    assert kinds["MISSION_ACK"].type == MissionResult.NO_SPACE
    assert "Only 655 items are supported" in kinds["STATUSTEXT"].text


def test_clear_all_for_type_all_is_unsupported(boat) -> None:  # type: ignore[no-untyped-def]
    """MISSION_CLEAR_ALL with ALL: UNSUPPORTED; one type at a time works."""
    _, port = boat
    gcs = raw_gcs(port)
    gcs.mav.mission_clear_all_send(1, 1, int(MissionType.ALL))
    assert wait(gcs, "MISSION_ACK").type == MissionResult.UNSUPPORTED
    gcs.mav.mission_clear_all_send(1, 1, int(MissionType.FENCE))
    assert wait(gcs, "MISSION_ACK").type == MissionResult.ACCEPTED


def test_fence_needs_mavlink2(boat) -> None:  # type: ignore[no-untyped-def]
    """On a MAVLink 1 link a fence upload is refused: UNSUPPORTED and "Need mavlink2 for item transfer"."""
    _, port = boat
    gcs = raw_gcs(port, mavlink1=True)  # heartbeats in MAVLink 1: the link is MAVLink 1
    time.sleep(0.3)
    v2 = raw_gcs(port)  # same GCS ids (255/190); its MISSION_COUNT is v2-framed so it can carry mission_type
    gcs.mav.heartbeat_send(6, 8, 0, 0, 0)
    time.sleep(0.3)
    v2.mav.mission_count_send(1, 1, 3, int(MissionType.FENCE))
    msgs = [wait(v2, ["STATUSTEXT", "MISSION_ACK"]) for _ in range(3)]
    texts = [m.text for m in msgs if m is not None and m.get_type() == "STATUSTEXT"]
    acks = [m.type for m in msgs if m is not None and m.get_type() == "MISSION_ACK"]
    assert "Need mavlink2 for item transfer" in texts and MissionResult.UNSUPPORTED in acks


def test_fence_with_wrong_vertex_count_fails_at_the_end(boat) -> None:  # type: ignore[no-untyped-def]
    """Vertex counts are checked after the last item: every item is requested, then MAV_MISSION_ERROR."""
    _, port = boat
    gcs = raw_gcs(port)
    gcs.mav.mission_count_send(1, 1, 3, 1)
    for seq in range(3):
        req = wait(gcs, "MISSION_REQUEST")
        assert req.seq == seq
        send_item(gcs, seq, cmd=int(MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION), frame=0, mtype=1, count=4)
    assert wait(gcs, "MISSION_ACK").type == MissionResult.ERROR


def test_auto_without_mission_is_refused(boat) -> None:  # type: ignore[no-untyped-def]
    """DO_SET_MODE AUTO with no mission: FAILED and "No Mission. Can't set AUTO."."""
    _, port = boat
    gcs = raw_gcs(port)
    gcs.mav.command_long_send(1, 1, int(MavCmd.DO_SET_MODE), 0, 1, 10, 0, 0, 0, 0, 0)
    msgs = [wait(gcs, ["STATUSTEXT", "COMMAND_ACK"]) for _ in range(2)]
    assert any(m.get_type() == "STATUSTEXT" and "No Mission" in m.text for m in msgs if m)
    assert any(m.get_type() == "COMMAND_ACK" and m.result == 4 for m in msgs if m)


def test_heartbeat_is_an_ardupilot_boat(boat) -> None:  # type: ignore[no-untyped-def]
    """HEARTBEAT: SURFACE_BOAT, ARDUPILOTMEGA, HOLD at boot."""
    _, port = boat
    gcs = raw_gcs(port)
    hb = wait(gcs, "HEARTBEAT")
    assert (hb.type, hb.autopilot, hb.custom_mode) == (11, 3, 4)


def upload_raw(gcs, n: int, mtype: int, cmd: int = 16, frame: int = 6, vertices: int = 0) -> int:  # type: ignore[no-untyped-def]
    """Answer every request of an upload of ``n`` items; the final MISSION_ACK result."""
    gcs.mav.mission_count_send(1, 1, n, mtype)
    while True:
        msg = wait(gcs, ["MISSION_REQUEST", "MISSION_ACK"], timeout_s=5)
        assert msg is not None, "the boat went silent"
        if msg.get_type() == "MISSION_ACK":
            return int(msg.type)
        send_item(gcs, msg.seq, cmd=cmd, frame=frame, mtype=mtype, count=vertices)


def test_boot_calibrating_gives_no_space_then_ready() -> None:
    """As ArduPilot SITL (7.1): first heartbeats CALIBRATING, an upload then gets NO_SPACE at once; a second later it works."""
    from pymavlink import mavutil

    vehicle, port = start_boat(calibrating_s=1.5)
    try:
        gcs = mavutil.mavlink_connection(f"udpout:127.0.0.1:{port}", source_system=255, source_component=190)
        gcs.mav.heartbeat_send(6, 8, 0, 0, 0)
        hb = wait(gcs, "HEARTBEAT")
        assert hb.system_status == 2  # MAV_STATE_CALIBRATING
        gcs.mav.mission_count_send(1, 1, 3, 0)
        ack = wait(gcs, ["MISSION_ACK", "MISSION_REQUEST"])
        assert ack.get_type() == "MISSION_ACK" and ack.type == MissionResult.NO_SPACE
        texts = []
        end = time.monotonic() + 5
        while time.monotonic() < end and "ArduPilot Ready" not in texts:
            m = wait(gcs, ["HEARTBEAT", "STATUSTEXT"], timeout_s=1)
            if m is not None and m.get_type() == "STATUSTEXT":
                texts.append(m.text)
        assert "ArduPilot Ready" in texts and wait(gcs, "HEARTBEAT").system_status == 4
        assert upload_raw(gcs, 3, 0) == MissionResult.ACCEPTED
    finally:
        vehicle.stop()


def test_streams_run_during_transfers(boat) -> None:  # type: ignore[no-untyped-def]
    """MISSION_CURRENT and a repeated STATUSTEXT keep coming while an upload is under way (~10 Hz each)."""
    _, port = boat
    gcs = raw_gcs(port)
    gcs.mav.mission_count_send(1, 1, 50, 0)
    seen = {"MISSION_CURRENT": 0, "STATUSTEXT": 0}
    end = time.monotonic() + 1.0
    while time.monotonic() < end:  # the upload stays open: we answer nothing for a second
        m = gcs.recv_match(type=["MISSION_CURRENT", "STATUSTEXT"], blocking=True, timeout=0.2)
        if m is not None:
            seen[m.get_type()] += 1
    assert seen["MISSION_CURRENT"] >= 5 and seen["STATUSTEXT"] >= 5


@pytest.mark.parametrize("n, result", [(83, MissionResult.ACCEPTED), (84, MissionResult.ERROR), (95, MissionResult.NO_SPACE)])
def test_fence_storage_in_bytes(boat, n: int, result: MissionResult) -> None:  # type: ignore[no-untyped-def]
    """
    As Rover 4.6.2 SITL: one polygon of 83 vertices (670 bytes) fits its 672 bytes; 84 (678) has every item
    requested, then ERROR and "Fence exceeds storage size" after the ACK; 95 items get NO_SPACE, "Only 84 items".
    """
    _, port = boat
    gcs = raw_gcs(port)
    if result == MissionResult.NO_SPACE:
        gcs.mav.mission_count_send(1, 1, n, 1)
        ack = wait(gcs, "MISSION_ACK")
        text = wait(gcs, "STATUSTEXT")
        assert ack.type == MissionResult.NO_SPACE and "Only 84 items are supported" in text.text
    else:
        got = upload_raw(gcs, n, 1, cmd=int(MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION), frame=0, vertices=n)
        assert got == result
        if result == MissionResult.ERROR:
            assert "Fence exceeds storage size" in wait(gcs, "STATUSTEXT").text


def test_an_exactly_full_fence_crashes_the_simulated_boat_as_it_does_the_sitl() -> None:
    """24 + 59 vertices (672 bytes, the end marker overruns): no final ACK, then nothing at all, not a heartbeat."""
    from usvmission.mission.fencestore import FenceStorage

    vehicle, port = start_boat()
    try:
        gcs = raw_gcs(port)
        items = [(24, int(MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION))] * 24 + \
                [(59, int(MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION))] * 59
        gcs.mav.mission_count_send(1, 1, len(items), 1)
        for _ in items:
            req = wait(gcs, "MISSION_REQUEST")
            n, cmd = items[req.seq]
            gcs.mav.mission_item_int_send(1, 1, req.seq, 0, cmd, 0, 0, n, 0, 0, 0, 218300000 + req.seq, 1126630000, 0, 1)
        assert FenceStorage().polygons_bytes([24, 59]) == 672
        assert wait(gcs, ["MISSION_ACK", "HEARTBEAT"], timeout_s=2.0) is None and vehicle.crashed
    finally:
        vehicle.stop()


def test_boat_leaving_the_water_runs_aground_and_stays() -> None:
    """Given the chart's water, a boat driven onto land stops there, says so, and its mission pauses."""
    from tests.conftest import DEMO_CHART
    from usvmission.mission.items import MissionItem
    from usvmission.mission.mavenums import MissionState
    from usvmission.sim.grounding import grounding_area
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import start_mission
    from usvmission.vehicle.protocol import upload

    water, frame = grounding_area([str(DEMO_CHART)], 1.2)
    vehicle, port = start_boat(speedup=2000, water=water, frame=frame)
    try:
        across = (MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=218300000, y=1126630000),
                  MissionItem(1, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=217144900, y=1125736250))
        with MavlinkLink(f"udpout:127.0.0.1:{port}") as link:
            link.connect(timeout_s=5)
            link.wait_ready()
            upload(link.port(), across, MissionType.MISSION)
            start_mission(link, check=None)  # this test is the simulated boat's grounding, not start's check
            end = time.monotonic() + 30
            while time.monotonic() < end and not vehicle.aground:
                time.sleep(0.1)
        assert vehicle.aground and vehicle.state_mission == MissionState.PAUSED
        stop = vehicle.position_lonlat()
        time.sleep(0.5)  # 1000 simulated seconds later it has not moved
        assert vehicle.position_lonlat() == stop and vehicle.reached == []
        assert any(t.startswith("Vehicle aground at") for t in vehicle.statustexts)
    finally:
        vehicle.stop()
