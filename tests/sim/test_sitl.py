"""SITL regression: plan the paper's scenario, fly it through a lossy link, check order, goal and groundings."""

from __future__ import annotations

import time

import pytest

from tests.conftest import ROOT
from usvmission.mission.export import mission_from_plan
from usvmission.mission.items import MissionParams
from usvmission.planner import plan
from usvmission.spec import load_spec


@pytest.mark.sitl
def test_paper_mission_on_simulated_boat_through_lossy_link() -> None:
    """Every task in the planned order, ending at the goal, never in unnavigable water, within a time bound."""
    from usvmission.sim.demo import fly

    result = plan(load_spec(ROOT / "missions" / "paper.toml"))
    mission, _ = mission_from_plan(result, MissionParams())
    t0 = time.monotonic()
    flight = fly(result, mission, speedup=2000, lossy=True, timeout_s=240, seed=3)
    assert time.monotonic() - t0 < 300
    assert flight["relay"]["dropped"] > 0 and flight["relay"]["duplicated"] > 0
    assert flight["visited_order"] == result.order_names[1:]
    assert flight["goal_error_m"] <= 2 * result.spec.vessel.arrived_radius_m
    assert flight["groundings"] == 0
    assert len(flight["track"]) > 100


@pytest.mark.sitl
@pytest.mark.ardupilot
def test_paper_mission_on_ardupilot_sitl() -> None:
    """The same upload and read-back against ArduPilot Rover SITL, when an ardurover binary is present."""
    from usvmission.sim import ardupilot

    if ardupilot.find_binary() is None:
        pytest.skip("no ardurover binary (set ARDUROVER or put it on PATH); usvmission never downloads ArduPilot")
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import monitor_mission, start_mission
    from usvmission.vehicle.transfer import upload_and_verify

    result = plan(load_spec(ROOT / "missions" / "paper.toml"))
    mission, _ = mission_from_plan(result, MissionParams())
    spec = result.spec
    sim = ardupilot.start(spec.start.lat_deg, spec.start.lon_deg, speedup=20)
    try:
        with MavlinkLink(sim.url) as link:
            link.connect(timeout_s=30)
            assert upload_and_verify(link.port(), mission).verified
            start_mission(link, ready_timeout_s=60)
            mon = monitor_mission(link, timeout_s=1800)
        assert mon.completed
    finally:
        sim.stop()
