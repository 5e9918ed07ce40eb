"""`.plan` and `.waypoints`: round trips, golden malformed files, and independent readers (MAVSDK, mavwp)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.conftest import ROOT
from usvmission.errors import PlanFormatError
from usvmission.mission.export import mission_from_plan
from usvmission.mission.formats.qgc_plan import read_plan, write_plan
from usvmission.mission.formats.wpl import read_waypoints, write_waypoints
from usvmission.mission.items import MissionParams
from usvmission.mission.mavenums import MavFrame
from usvmission.planner import plan
from usvmission.spec import load_spec

PLANS = ROOT / "tests" / "data" / "plans"


@pytest.fixture(scope="module")
def mission():  # type: ignore[no-untyped-def]
    return mission_from_plan(plan(load_spec(ROOT / "missions" / "paper.toml")), MissionParams())[0]


@pytest.fixture(scope="module")
def mavsdk():  # type: ignore[no-untyped-def]
    from tests.mavsdk_peer import MavsdkPeers

    peers = MavsdkPeers()
    yield peers
    peers.close()


def same_items(a, b, keep=(1, 2, 3, 4)) -> bool:  # type: ignore[no-untyped-def]
    return len(a) == len(b) and all(x.same_as(y, keep) for x, y in zip(a, b))


def test_plan_round_trip(mission, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """write -> read gives the same mission, fence and rally items, exactly (degE7)."""
    path = tmp_path / "m.plan"
    write_plan(mission, path)
    back = read_plan(path)
    assert same_items(back.items, mission.items) and same_items(back.fence, mission.fence)
    assert same_items(back.rally, mission.rally)
    assert [it.frame for it in back.items[1:]] == [it.frame for it in mission.items[1:]]


def test_waypoints_round_trip(mission, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """write -> read of WPL 110 gives the same items."""
    path = tmp_path / "m.waypoints"
    write_waypoints(mission, path)
    back = read_waypoints(path)
    assert same_items(back.items, mission.items)
    lines = path.read_text().splitlines()
    assert lines[0] == "QGC WPL 110" and all(len(ln.split("\t")) == 12 for ln in lines[1:])
    assert len(lines[1].split("\t")[8].split(".")[1]) >= 8


def _mavsdk_items(items):  # type: ignore[no-untyped-def]
    from usvmission.mission.items import MissionItem
    from usvmission.mission.mavenums import MavCmd, MissionType

    return [MissionItem(i.seq, MavFrame(i.frame), MavCmd(i.command), i.current, i.autocontinue, i.param1, i.param2,
                        i.param3, i.param4, i.x, i.y, i.z, MissionType(i.mission_type)) for i in items]


def test_mavsdk_reads_our_plan(mission, mavsdk, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """MAVSDK's import_qgroundcontrol_mission gives back our mission (home excluded), fence and rally items."""
    path = tmp_path / "m.plan"
    write_plan(mission, path)
    data = mavsdk.mission_raw.import_qgroundcontrol_mission(str(path))
    # the MAVSDK autopilot peer is not ArduPilot, so MAVSDK does not prepend home: compare from item 1
    assert same_items(_mavsdk_items(data.mission_items), list(mission.items[1:]))
    assert same_items(_mavsdk_items(data.geofence_items), list(mission.fence))
    assert same_items(_mavsdk_items(data.rally_items), list(mission.rally))


def test_mavsdk_reads_our_waypoints(mission, mavsdk, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """MAVSDK's import_mission_planner_mission reads every row of our .waypoints, home row included."""
    path = tmp_path / "m.waypoints"
    write_waypoints(mission, path)
    data = mavsdk.mission_raw.import_mission_planner_mission(str(path))
    assert same_items(_mavsdk_items(data.mission_items), list(mission.items))


def test_mavwp_reads_our_waypoints(mission, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """pymavlink's mavwp loader gives the same commands, frames and positions."""
    from pymavlink import mavwp

    path = tmp_path / "m.waypoints"
    write_waypoints(mission, path)
    loader = mavwp.MAVWPLoader()
    n = loader.load(str(path))
    assert n == len(mission.items)
    for k, ours in enumerate(mission.items):
        wp = loader.wp(k)
        assert wp.command == ours.command
        assert round(wp.x * 1e7) == ours.x and round(wp.y * 1e7) == ours.y
        assert wp.param1 == pytest.approx(ours.param1)


def test_we_read_the_minimal_qgc_plan() -> None:
    """The reference minimal boat plan (with fence and rally) loads; home becomes item 0."""
    m = read_plan(PLANS / "valid.plan")
    assert m.items[0].x == 470000000 and len(m.items) == 3
    assert len(m.fence) == 4 and len(m.rally) == 1


@pytest.mark.parametrize(
    "name, key",
    [
        ("wrong_overall_version.plan", "version"),
        ("wrong_mission_version.plan", "mission.version"),
        ("without_mission.plan", "mission"),
        ("without_geofence.plan", "geoFence"),
        ("wrong_geofence_version.plan", "geoFence.version"),
        ("without_rally.plan", "rallyPoints"),
        ("wrong_filetype.plan", "fileType"),
        ("short_params.plan", "mission.items[0].params"),
        ("complex_item.plan", "mission.items[0].type"),
        ("item_without_command.plan", "mission.items[0].command"),
        ("bad_home.plan", "mission.plannedHomePosition"),
        ("not_json.plan", "(file)"),
    ],
)
def test_golden_malformed_plans(name: str, key: str) -> None:
    """Each malformed file raises PlanFormatError naming the key."""
    with pytest.raises(PlanFormatError) as info:
        read_plan(PLANS / name)
    assert info.value.key == key
    assert name in str(info.value) and "; expected " in str(info.value)


def test_export_cli_converts(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """`usvmission export NAME.plan --format waypoints` and a malformed plan's one-line error."""
    from usvmission.cli.main import main

    out = tmp_path / "x"
    assert main(["export", str(PLANS / "valid.plan"), "--format", "waypoints", "-o", str(out)]) == 0
    assert read_waypoints(out.with_suffix(".waypoints")).items[1].x == 470010000
    assert main(["export", str(PLANS / "without_geofence.plan"), "--format", "plan", "-o", str(out)]) == 1
    err = capsys.readouterr().err
    assert "geoFence" in err and err.count("\n") == 1
