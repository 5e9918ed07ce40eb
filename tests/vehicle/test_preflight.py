"""Pre-flight checks: nothing is sent to a vehicle that would refuse it, so the old mission stays; limits learned."""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.fake_vehicle import FakeClock, FakeVehicle
from usvmission.errors import InvalidItemError, MissionLimitError, MissionRejected
from usvmission.mission.items import Mission, MissionItem, to_e7
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionResult, MissionType
from usvmission.mission.validate import check_mission
from usvmission.vehicle.preflight import VehicleLimits, preflight
from usvmission.vehicle.protocol import MissionAck, MissionCount, TransferParams
from usvmission.vehicle.transfer import upload_and_verify


def mission(n: int, lat: float = 21.83, fence: int = 0) -> Mission:
    items = tuple(MissionItem(k, MavFrame.GLOBAL_RELATIVE_ALT_INT, MavCmd.NAV_WAYPOINT, x=to_e7(lat), y=to_e7(112.66))
                  for k in range(n))
    verts = tuple(MissionItem(k, MavFrame.GLOBAL_INT, MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION, param1=fence,
                              x=to_e7(21.8 + k * 1e-4), y=to_e7(112.6), mission_type=MissionType.FENCE) for k in range(fence))
    return Mission(lat, 112.66, items, verts)


@given(st.floats(-1e3, 1e3, allow_nan=False), st.floats(-1e3, 1e3, allow_nan=False))
def test_positions_out_of_range_are_refused(lat: float, lon: float) -> None:
    """Exactly the items with |lat| > 90 or |lon| > 180 are refused, naming the item and the value."""
    m = Mission(0, 0, (MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT),
                       MissionItem(1, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=to_e7(lat), y=to_e7(lon))))
    bad = abs(to_e7(lat) / 1e7) > 90 or abs(to_e7(lon) / 1e7) > 180
    if bad:
        with pytest.raises(InvalidItemError, match="mission item 1: (latitude|longitude)"):
            check_mission(m)
    else:
        check_mission(m)


def test_wrong_command_for_the_list_and_bad_seq() -> None:
    m = mission(3)
    with pytest.raises(InvalidItemError, match="NAV_RALLY_POINT does not belong in a mission list"):
        check_mission(replace(m, items=m.items[:2] + (replace(m.items[2], command=MavCmd.NAV_RALLY_POINT),)))
    with pytest.raises(InvalidItemError, match="item 1: has seq 2"):
        check_mission(replace(m, items=(m.items[0], m.items[2])))


def test_refused_before_sending_the_vehicle_keeps_its_mission() -> None:
    """Latitude 123 or 2000 items: refused with nothing sent (ArduPilot would truncate its mission at MISSION_COUNT)."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    for bad, err in ((mission(5, lat=123.0), InvalidItemError), (mission(2000), MissionLimitError)):
        with pytest.raises(err):
            upload_and_verify(v, bad)  # type: ignore[arg-type]
        assert v.sent == []
    with pytest.raises(MissionLimitError, match="95 fence items, the vehicle stores at most 83.*keeps its current mission"):
        preflight(mission(5, fence=95), VehicleLimits())


def test_limit_learned_from_the_vehicle_text() -> None:
    """ "Only 84 items are supported" after a fence NO_SPACE: the error says 83 fit (return point counted)."""
    assert VehicleLimits().learned(MissionType.FENCE, ["Fence exceeds storage size", "Only 84 items are supported"]).fence_items == 83
    assert VehicleLimits().learned(MissionType.MISSION, ["Only 655 items are supported"]).mission_items == 655
    clock = FakeClock()
    v = FakeVehicle(clock, limit=40)
    with pytest.raises(MissionRejected, match="stores at most 39 fence items, 60 were sent.*keeps its current mission"):
        upload_and_verify(v, mission(3, fence=60), limits=VehicleLimits(fence_items=100),  # type: ignore[arg-type]
                          params=TransferParams(timeout_s=0.1))
    assert not any(isinstance(m, MissionCount) and m.mission_type == MissionType.MISSION for m in v.sent)


class Booting:
    """A readiness probe for a vehicle still CALIBRATING at the first upload and ready from the second wait on."""

    def __init__(self) -> None:
        self.waits = 0

    def wait_ready(self, timeout_s: float = 30.0) -> bool:
        self.waits += 1
        return self.waits > 1

    def not_ready_since(self, t_s: float) -> bool:
        return self.waits < 2


def test_no_space_while_booting_is_retried_once_ready() -> None:
    """The first MISSION_COUNT to a calibrating vehicle gets NO_SPACE; it is sent again once the vehicle is ready."""
    clock = FakeClock()
    v = FakeVehicle(clock)
    first = {"done": False}
    original = v.send

    def send(m):  # type: ignore[no-untyped-def]
        if isinstance(m, MissionCount) and not first["done"]:
            first["done"] = True
            v.sent.append(m)
            v.inbox.append(MissionAck(MissionResult.NO_SPACE, m.mission_type))
            return
        original(m)

    v.send = send  # type: ignore[method-assign]
    probe = Booting()
    report = upload_and_verify(v, mission(4), fence=False, rally=False, readiness=probe)  # type: ignore[arg-type]
    assert report.verified and probe.waits == 2
    assert sum(isinstance(m, MissionCount) for m in v.sent) == 2


def test_no_space_from_a_ready_vehicle_is_not_retried() -> None:
    clock = FakeClock()
    v = FakeVehicle(clock, limit=3)

    class Ready:
        def wait_ready(self, timeout_s: float = 30.0) -> bool:
            return False

        def not_ready_since(self, t_s: float) -> bool:
            return False

    with pytest.raises(MissionRejected, match="NO_SPACE"):
        upload_and_verify(v, mission(5), fence=False, rally=False, readiness=Ready(),  # type: ignore[arg-type]
                          limits=VehicleLimits(mission_items=10))
    assert sum(isinstance(m, MissionCount) for m in v.sent) == 1
