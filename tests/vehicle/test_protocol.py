"""The GCS mission protocol against a fake vehicle and fake clock (no sockets)."""

from __future__ import annotations

import pytest

from tests.fake_vehicle import FakeClock, FakeVehicle
from usvmission.errors import LinkTimeout, MissionRejected
from usvmission.mission.items import MissionItem
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionResult, MissionType
from usvmission.vehicle.protocol import (
    MissionAck,
    MissionCount,
    MissionItemMsg,
    MissionRequest,
    MissionRequestList,
    RoundTrip,
    TransferParams,
    download,
    upload,
)


def items(n: int) -> tuple[MissionItem, ...]:
    return tuple(MissionItem(k, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=210000000 + k, y=1120000000 + k)
                 for k in range(n))


def drop_item_once(seq: int):  # type: ignore[no-untyped-def]
    """A ``drop`` that loses the first MISSION_ITEM_INT of ``seq`` sent to the vehicle, and nothing else."""
    lost = {"done": False}

    def drop(m) -> bool:  # type: ignore[no-untyped-def]
        if isinstance(m, MissionItemMsg) and m.item.seq == seq and not lost["done"]:
            lost["done"] = True
            return True
        return False

    return drop


def item_msgs(v: FakeVehicle) -> list[int]:
    return [m.item.seq for m in v.sent if isinstance(m, MissionItemMsg)]


@pytest.mark.parametrize("request_int", [False, True])
def test_happy_path_answers_request_40_and_51_with_item_int(request_int: bool) -> None:
    """MISSION_REQUEST (40, ArduPilot) and _INT alike get MISSION_ITEM_INT; the vehicle stores every item."""
    clock = FakeClock()
    v = FakeVehicle(clock, request_int=request_int)
    assert upload(v, items(5), MissionType.MISSION, clock=clock) is True
    assert [it.seq for it in v.stored] == list(range(5))
    assert item_msgs(v) == list(range(5))
    assert all(isinstance(m, MissionItemMsg) for m in v.sent[1:])


def test_requests_out_of_order_and_repeated() -> None:
    """Requests are answered by seq whatever their order or repetition."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    v.extra = {2: [MissionRequest(0, MissionType.MISSION, False), MissionRequest(1, MissionType.MISSION, False)]}
    assert upload(v, items(4), MissionType.MISSION, clock=clock)
    assert [it.seq for it in v.stored] == [0, 1, 2, 3]
    assert item_msgs(v).count(0) == 2 and item_msgs(v).count(1) == 2


def test_dropped_request_then_retry() -> None:
    """A lost item is re-sent after the per-message timeout."""
    clock = FakeClock()
    drop = drop_item_once(2)
    v = FakeVehicle(clock, drop=drop)
    assert upload(v, items(4), MissionType.MISSION, TransferParams(timeout_s=1.0), clock=clock)
    assert [it.seq for it in v.stored] == [0, 1, 2, 3] and item_msgs(v).count(2) == 2
    assert 1.0 <= clock.t < 2.0


def test_lost_count_is_resent() -> None:
    """Nothing requested yet: MISSION_COUNT goes out again."""
    clock = FakeClock()
    first = {"n": 0}

    def drop(m):  # type: ignore[no-untyped-def]
        if isinstance(m, MissionCount):
            first["n"] += 1
            return first["n"] == 1
        return False

    v = FakeVehicle(clock, drop=drop)
    assert upload(v, items(3), MissionType.MISSION, clock=clock)
    assert sum(isinstance(m, MissionCount) for m in v.sent) == 2


def test_invalid_sequence_mid_transfer_is_recoverable() -> None:
    """ArduPilot NACKs a duplicate with INVALID_SEQUENCE and carries on; so do we."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    v.extra = {3: [MissionAck(MissionResult.INVALID_SEQUENCE, MissionType.MISSION)]}
    assert upload(v, items(6), MissionType.MISSION, clock=clock)
    assert len(v.stored) == 6


def test_a_transfer_the_vehicle_cancels_midway_is_started_again() -> None:
    """ArduPilot cancels an upload its own timer gave up on (OPERATION_CANCELLED): the upload starts again."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    v.extra = {2: [MissionAck(MissionResult.OPERATION_CANCELLED, MissionType.MISSION)]}
    assert upload(v, items(6), MissionType.MISSION, clock=clock)
    assert len(v.stored) == 6 and sum(isinstance(m, MissionCount) for m in v.sent) == 2


def test_a_vehicle_that_cancels_every_time_is_a_rejection_after_the_restarts() -> None:
    clock = FakeClock()
    v = FakeVehicle(clock)
    cancel = MissionAck(MissionResult.OPERATION_CANCELLED, MissionType.MISSION)
    v.extra = {2: [cancel] * 10}
    params = TransferParams(restarts=2)
    with pytest.raises(MissionRejected, match="OPERATION_CANCELLED"):
        upload(v, items(6), MissionType.MISSION, params, clock=clock)


def test_stale_accepted_ack_does_not_end_the_upload() -> None:
    """An ACCEPTED before the last item went out (a duplicate from earlier) is ignored."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    v.extra = {1: [MissionAck(MissionResult.ACCEPTED, MissionType.MISSION)]}
    assert upload(v, items(4), MissionType.MISSION, clock=clock)
    assert len(v.stored) == 4


def test_no_space_is_reported_with_the_limit() -> None:
    """NO_SPACE ends the upload, by name, with the vehicle's STATUSTEXT naming its limit."""
    clock = FakeClock()
    v = FakeVehicle(clock, limit=3)
    with pytest.raises(MissionRejected, match="NO_SPACE.*Only 3 items are supported") as info:
        upload(v, items(5), MissionType.MISSION, clock=clock)
    assert info.value.result == "NO_SPACE"


def test_silent_vehicle_fails_within_deadline() -> None:
    """A vehicle that never answers: LinkTimeout naming MISSION_COUNT, within retries x timeout (no hang)."""
    clock = FakeClock()
    v = FakeVehicle(clock, silent=True)
    params = TransferParams(timeout_s=1.5, retries=5)
    with pytest.raises(LinkTimeout, match="MISSION_COUNT") as info:
        upload(v, items(3), MissionType.MISSION, params, clock=clock)
    assert info.value.retries == 5
    assert clock.t <= params.deadline_for(3) + 1e-9
    assert sum(isinstance(m, MissionCount) for m in v.sent) == 6


def test_timeout_mid_transfer_names_the_stage() -> None:
    """Going silent after item 1: the error names the request it was waiting for."""
    clock = FakeClock()
    v = FakeVehicle(clock, drop=lambda m: isinstance(m, MissionItemMsg) and m.item.seq >= 2)
    with pytest.raises(LinkTimeout, match=r"MISSION_REQUEST seq=3"):
        upload(v, items(5), MissionType.MISSION, TransferParams(timeout_s=0.5, retries=2), clock=clock)


def test_lost_final_ack_leaves_the_verdict_to_read_back() -> None:
    """Every item delivered but the ACK lost: upload() returns False, not an error."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    original = v.send

    def send(m):  # type: ignore[no-untyped-def]
        original(m)
        if v.inbox and isinstance(v.inbox[-1], MissionAck) and v.inbox[-1].result == MissionResult.ACCEPTED:
            v.inbox.pop()

    v.send = send  # type: ignore[method-assign]
    assert upload(v, items(3), MissionType.FENCE, TransferParams(timeout_s=0.2, retries=2), clock=clock) is False
    assert len(v.stored) == 3


def test_download_round_trip_with_losses() -> None:
    """Download asks for items again when one is lost, and ends with an ACK."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    upload(v, items(7), MissionType.MISSION, clock=clock)
    lost = {4}
    v.drop = lambda m: isinstance(m, MissionRequest) and m.seq in lost and not lost.discard(m.seq)  # type: ignore[func-returns-value]
    got = download(v, MissionType.MISSION, TransferParams(timeout_s=0.3), clock=clock)
    assert [it.seq for it in got] == list(range(7))
    assert isinstance(v.sent[-1], MissionAck)


def test_late_accepted_ack_during_download_is_ignored() -> None:
    """A duplicated ACCEPTED from the upload arriving during the download does not end it."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    upload(v, items(3), MissionType.MISSION, clock=clock)
    v.inbox.append(MissionAck(MissionResult.ACCEPTED, MissionType.MISSION))
    got = download(v, MissionType.MISSION, clock=clock)
    assert len(got) == 3


def sends_of(v: FakeVehicle, kind: type) -> list[float]:
    return [t for t, m in v.send_times if isinstance(m, kind)]


@pytest.mark.parametrize("chatter", ["statustext", "stale request"])
def test_unrelated_traffic_never_extends_the_retry_timer(chatter: str) -> None:
    """A lost MISSION_REQUEST_LIST is re-sent one timeout later although the vehicle chatters every 0.1 s."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    upload(v, items(3), MissionType.MISSION, clock=clock)
    lost = {"n": 0}

    def drop(m):  # type: ignore[no-untyped-def]
        if isinstance(m, MissionRequestList):
            lost["n"] += 1
            return lost["n"] == 1
        return False

    v.drop = drop
    v.chatter_s = 0.1
    if chatter == "stale request":  # a late duplicate of an upload request: not the reply awaited
        v.chatter = lambda: MissionRequest(1, MissionType.MISSION, False)
    t0 = clock.t
    got = download(v, MissionType.MISSION, TransferParams(timeout_s=1.5), clock=clock)
    assert len(got) == 3
    first, second = sends_of(v, MissionRequestList)[:2]
    assert second - first == pytest.approx(1.5, abs=0.11) and first >= t0


def test_other_mission_traffic_does_not_extend_the_item_timer() -> None:
    """While item 2 is lost, requests of another mission type, NACKs and STATUSTEXT do not postpone its re-send."""
    clock = FakeClock()
    drop = drop_item_once(2)
    noise = iter([MissionRequest(2, MissionType.FENCE, False), MissionAck(MissionResult.INVALID_SEQUENCE, MissionType.MISSION),
                  MissionAck(MissionResult.ACCEPTED, MissionType.RALLY)] * 100)
    v = FakeVehicle(clock, drop=drop, chatter_s=0.1, chatter=lambda: next(noise))
    assert upload(v, items(4), MissionType.MISSION, TransferParams(timeout_s=1.0), clock=clock)
    sent2 = [t for t, m in v.send_times if isinstance(m, MissionItemMsg) and m.item.seq == 2]
    assert len(sent2) == 2 and sent2[1] - sent2[0] == pytest.approx(1.0, abs=0.11)
    assert [it.seq for it in v.stored] == [0, 1, 2, 3]


def test_adaptive_timeout_follows_the_round_trip() -> None:
    """By default the timeout adapts: on a fast link a lost item is re-sent after the 0.1 s floor, not 1.5 s."""
    clock = FakeClock()
    drop = drop_item_once(8)
    v = FakeVehicle(clock, drop=drop)
    rtt = RoundTrip(TransferParams())
    assert upload(v, items(10), MissionType.MISSION, clock=clock, rtt=rtt)
    sent8 = [t for t, m in v.send_times if isinstance(m, MissionItemMsg) and m.item.seq == 8]
    assert rtt.samples >= 8 and sent8[1] - sent8[0] == pytest.approx(0.1, abs=0.02)


def test_adaptive_timeout_backs_off_to_its_bound() -> None:
    """A silent vehicle: re-sends spaced 1.0, 1.5, 2.25 -> capped at 2.0 s; then LinkTimeout, no hang."""
    clock = FakeClock()
    v = FakeVehicle(clock, silent=True)
    params = TransferParams()
    with pytest.raises(LinkTimeout, match="MISSION_COUNT"):
        upload(v, items(3), MissionType.MISSION, params, clock=clock)
    times = sends_of(v, MissionCount)
    gaps = [b - a for a, b in zip(times, times[1:])]
    assert len(times) == params.retries + 1
    assert gaps[:3] == pytest.approx([1.0, 1.5, 2.0]) and max(gaps) == pytest.approx(2.0)
    assert clock.t <= params.deadline_for(3)


def test_deadline_scales_with_item_count() -> None:
    """The overall deadline grows with the number of items (a 650-item upload is not cut at a fixed time)."""
    p = TransferParams()
    assert p.deadline_for(650) - p.deadline_for(50) >= 600 * 0.5
    assert TransferParams(deadline_s=7).deadline_for(650) == 7
