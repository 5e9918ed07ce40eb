"""A fleet's plan on the demo chart: every line once, every route clean, the boats apart, sooner than one boat."""

from __future__ import annotations

import functools
from dataclasses import replace

import numpy as np
import pytest

from tests.conftest import ROOT
from usvmission.errors import BlockedPointError
from usvmission.fleet import FleetPlan, boat_result, plan_fleet
from usvmission.routing.deconflict import SLACK_STEP_S, TimedTrack, nearest_approach
from usvmission.routing.network import Point
from usvmission.spec import load_spec

SPEC = ROOT / "missions" / "fleet.toml"


@functools.cache
def fleet() -> FleetPlan:
    return plan_fleet(load_spec(SPEC))


def test_every_line_is_sailed_once_whole_by_one_boat_and_every_route_is_clean() -> None:
    fp = fleet()
    laid = [(sv.name, k + 1) for sv in fp.surveys for k, line in enumerate(sv.lines) if len(line) >= 2]
    shared = sorted(line for b in fp.boats for line in b.lines)
    assert shared == sorted(laid)  # each line once, none left
    for b in fp.boats:
        assert b.check is not None and not b.check.alarms, [a.line() for a in b.check.alarms]
        assert np.allclose(b.route.waypoints_latlon[0], (b.boat.lat_deg, b.boat.lon_deg), atol=1e-7)
        # each of its lines is in its route, point for point, in one direction or the other
        xy = b.route.xy
        for (s, e, k), (name, number) in zip(b.route.lines, b.lines):
            line = fp.surveys[k].lines[number - 1]
            sailed = xy[s:e + 1]
            assert np.allclose(sailed, line) or np.allclose(sailed, line[::-1])


def test_no_two_boats_come_nearer_than_the_separation_though_off_their_lines_and_times() -> None:
    fp = fleet()
    tracks = [TimedTrack.sailed(b.boat.name, b.route.xy, b.boat.vessel.cruise_speed_mps,
                                {k: p.dwell_s for k, p in b.route.stops.items() if p.dwell_s > 0}).delayed(b.wait_s)
              for b in fp.boats]
    slack = fp.spec.slack_s
    assert slack == 30.0 and fp.spec.track_error_m == 3.0  # the defaults
    need = fp.spec.separation_m + 2 * fp.spec.track_error_m  # apart though both are off their lines
    pairs = [(i, j) for i in range(3) for j in range(i + 1, 3)]
    near = min(nearest_approach(tracks[i], tracks[j], slack).distance_m for i, j in pairs)
    assert fp.report()["nearest_approach_m"] == pytest.approx(near, abs=0.1)
    # the exact approach of the boats with one of each pair late or early by up to the slack keeps them apart (to
    # the sampling's bound: half a step at both boats' speeds)
    for i, j in pairs:
        bound = 0.5 * SLACK_STEP_S * (tracks[i].top_speed_mps + tracks[j].top_speed_mps)
        for shift in np.linspace(-slack, slack, 13):
            assert nearest_approach(tracks[i].delayed(shift), tracks[j]).distance_m >= need - bound


def test_three_boats_finish_the_survey_in_under_half_the_time_of_one() -> None:
    spec = load_spec(SPEC)
    one = plan_fleet(replace(spec, boats=spec.boats[:1]))
    assert len(one.boats[0].lines) == sum(len(b.lines) for b in fleet().boats)
    assert fleet().makespan_s < 0.5 * one.makespan_s


def test_each_boat_exports_its_own_mission_with_the_line_switches_and_its_wait() -> None:
    from usvmission.mission.files import build_missions
    from usvmission.mission.mavenums import MavCmd

    fp = fleet()
    assert any(b.wait_s > 0 for b in fp.boats)
    for k, b in enumerate(fp.boats):
        missions, _ = build_missions(boat_result(fp, k))
        first = missions[0].waypoints()[0]  # a boat that waits holds at its start, a waypoint where it is
        at_start = (first.lat_deg, first.lon_deg) == pytest.approx((b.boat.lat_deg, b.boat.lon_deg), abs=1e-7)
        assert (at_start and first.param1 == b.wait_s) if b.wait_s else not at_start
        relays = [it for m in missions for it in m.items if it.command == MavCmd.DO_SET_RELAY]
        assert len(relays) == 2 * len(b.lines)  # on at each line's start, off at its end
        assert missions[0].cruise_speed_mps == b.boat.vessel.cruise_speed_mps


def test_a_task_on_land_is_named() -> None:
    spec = load_spec(SPEC)
    on_land = replace(spec, tasks=(Point("on the island", 21.70, 112.736),))
    with pytest.raises(BlockedPointError, match="on the island"):
        plan_fleet(on_land)


def test_a_fleet_spec_given_where_one_mission_is_meant_is_refused_not_planned_for_one_boat(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    """`export SPEC` (and `upload SPEC`) plan a spec for one vehicle: a fleet spec was planned for its first boat
    alone."""
    from usvmission.cli.main import main

    assert main(["export", str(SPEC), "--format", "plan", "-o", str(tmp_path / "x.plan")]) == 1
    assert not (tmp_path / "x.plan").exists()
    line = capsys.readouterr().err.strip()
    assert line.startswith("error: SpecError: ") and "fleet spec" in line and "NAME-BOAT.plan" in line


def test_boats_launched_from_one_place_are_planned_to_leave_one_after_the_other() -> None:
    """alpha and bravo start side by side at one slipway: planned, not warned of; one waits for the other to go."""
    spec = load_spec(SPEC)
    a, b, c = spec.boats
    fp = plan_fleet(replace(spec, boats=(a, replace(b, lat_deg=a.lat_deg, lon_deg=a.lon_deg + 0.00003), c)))
    assert not fp.parted.conflicts
    assert fp.boats[0].wait_s > 0 or fp.boats[1].wait_s > 0
    assert fp.parted.nearest_m >= spec.separation_m + 2 * spec.track_error_m
