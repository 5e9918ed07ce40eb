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
