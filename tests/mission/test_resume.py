"""Resuming a survey that stopped mid-line: the rejoin before the stop, the sensor state, the plan's rest unchanged."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from usvmission.errors import MissionError
from usvmission.geo import geodesic_distance_m, metric_frame
from usvmission.mission.items import Mission, MissionItem, renumber, waypoint
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.mission.resume import (
    Progress,
    along_leg,
    mission_digest,
    read_progress,
    resume_mission,
    sensors_at,
    stop_on_leg,
    write_progress,
)

HOME = (21.83, 112.663)
ON = MissionItem(0, MavFrame.MISSION, MavCmd.DO_SET_RELAY, param1=0, param2=1)
OFF = MissionItem(0, MavFrame.MISSION, MavCmd.DO_SET_RELAY, param1=0, param2=0)


def at(x: float, y: float) -> tuple[float, float]:
    lon, lat = metric_frame(HOME[1], HOME[0]).to_lonlat([x], [y])
    return float(lat[0]), float(lon[0])


def survey() -> Mission:
    """Two 400 m lines 40 m apart with a relay switched at their ends, then a goal."""
    wp = [waypoint(*at(x, y), 0.0, 5.0) for x, y in [(0, 100), (400, 100), (400, 140), (0, 140), (0, 300)]]
    home = MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=round(HOME[0] * 1e7), y=round(HOME[1] * 1e7))
    items = [home, wp[0], ON, wp[1], OFF, wp[2], ON, wp[3], OFF, wp[4]]
    return Mission(HOME[0], HOME[1], renumber(items, MissionType.MISSION), cruise_speed_mps=2.0)


def test_a_stop_mid_line_rejoins_before_it_with_the_sensor_on_and_leaves_no_gap() -> None:
    plan = survey()
    stop = at(0.4 * 400, 140)  # 60 % down the second line (sailed 400 -> 0), seq 7 its end
    boat = at(100, 200)  # drifted away after the stop
    r = resume_mission(plan, 7, stop, boat, rejoin_m=30)
    cmds = [(int(it.command), it.param2) for it in r.mission.items]
    assert cmds[1] == (int(MavCmd.DO_SET_RELAY), 0.0)  # off for the way back
    assert cmds[2][0] == int(MavCmd.NAV_WAYPOINT) and cmds[3] == (int(MavCmd.DO_SET_RELAY), 1.0)  # rejoin, then on
    assert r.plan_seq == (0, -1, -1, -1, 7, 8, 9)
    assert [it.same_as(plan.items[s]) for it, s in zip(r.mission.items[4:], r.plan_seq[4:])] == [True] * 3
    before = geodesic_distance_m(plan.items[5].lon_deg, plan.items[5].lat_deg, stop[1], stop[0])  # line start to stop
    after = geodesic_distance_m(r.rejoin_lon_deg, r.rejoin_lat_deg, plan.items[7].lon_deg, plan.items[7].lat_deg)
    assert before + after - r.redone_m == pytest.approx(400, abs=0.5)  # the line sensed end to end, no gap
    assert r.redone_m == pytest.approx(30, abs=0.5)
    assert (r.mission.home_lat_deg, r.mission.home_lon_deg) == boat


def test_a_stop_on_a_transit_leg_switches_nothing() -> None:
    plan = survey()
    r = resume_mission(plan, 5, at(400, 120), at(420, 120))
    assert not any(it.command == MavCmd.DO_SET_RELAY for it in r.mission.items[:3])
    assert sensors_at(plan.items, 5) == ([], [])
    on, off = sensors_at(plan.items, 7)
    assert on[0].param2 == 1 and off[0].param2 == 0


def test_the_rejoin_is_never_before_the_leg_start_and_a_router_transit_is_kept_in_order() -> None:
    plan = survey()
    r = resume_mission(plan, 7, at(390, 140), at(420, 200), transit=[at(420, 180), at(410, 160)], rejoin_m=100)
    assert r.redone_m == pytest.approx(10, abs=0.5)  # only 10 m were sailed: rejoin at the line's start
    assert geodesic_distance_m(r.rejoin_lon_deg, r.rejoin_lat_deg, plan.items[5].lon_deg, plan.items[5].lat_deg) < 0.5
    wps = [it for it in r.mission.items[1:] if it.command == MavCmd.NAV_WAYPOINT]
    assert [(round(w.lat_deg, 6), round(w.lon_deg, 6)) for w in wps[:2]] == [tuple(round(v, 6) for v in p)
                                                                             for p in (at(420, 180), at(410, 160))]


@given(st.floats(0, 1), st.floats(0, 500))
def test_the_rejoin_lies_on_the_leg_rejoin_m_before_the_stop(f: float, rejoin_m: float) -> None:
    plan = survey()
    stop = at(400 * (1 - f), 140)
    r = resume_mission(plan, 7, stop, at(0, 0), rejoin_m=rejoin_m)
    lat, lon, done, length = stop_on_leg(plan, 7, r.rejoin_lat_deg, r.rejoin_lon_deg)
    assert geodesic_distance_m(lon, lat, r.rejoin_lon_deg, r.rejoin_lat_deg) < 0.01  # on the leg
    assert length == pytest.approx(400, abs=0.5)
    assert r.redone_m == pytest.approx(min(rejoin_m, f * 400), abs=0.05)
    assert along_leg(plan, 7, done) == pytest.approx((r.rejoin_lat_deg, r.rejoin_lon_deg), abs=1e-7)


def test_refusals() -> None:
    plan = survey()
    with pytest.raises(MissionError, match="not a waypoint"):
        resume_mission(plan, 6, at(0, 140), at(0, 0))  # seq 6 is the relay command
    jumpy = Mission(HOME[0], HOME[1], renumber([*plan.items, MissionItem(0, MavFrame.MISSION, MavCmd.DO_JUMP, param1=1)],
                                               MissionType.MISSION))
    with pytest.raises(MissionError, match="DO_JUMP"):
        resume_mission(jumpy, 7, at(0, 140), at(0, 0))


def test_the_progress_record_round_trips_and_a_bad_one_is_named(tmp_path: Path) -> None:
    plan = survey()
    p = Progress(mission_digest(plan), mission_digest(plan), tuple(range(len(plan.items))), 7, (1, 3, 5), 21.8, 112.6,
                 12.5)
    write_progress(tmp_path / "p.json", p)
    assert read_progress(tmp_path / "p.json") == p
    assert p.current_in_plan() == 7
    (tmp_path / "bad.json").write_text("{\"plan_digest\": 1}")
    with pytest.raises(MissionError, match="not a progress record"):
        read_progress(tmp_path / "bad.json")
    with pytest.raises(MissionError, match="no progress record"):
        read_progress(tmp_path / "none.json")
    other = Mission(HOME[0], HOME[1], plan.items[:-1])
    assert mission_digest(other) != mission_digest(plan)


def test_a_record_that_cannot_be_written_is_one_error_not_a_traceback(tmp_path: Path) -> None:
    plan = survey()
    d = mission_digest(plan)
    (tmp_path / "file.txt").write_text("a file, not a folder")
    with pytest.raises(MissionError, match="cannot write the progress record"):
        write_progress(tmp_path / "file.txt" / "p.json", Progress(d, d, (0,), 0, (), 21.8, 112.6, 0.0))
