"""
Against the real autopilot: ArduPilot Rover 4.6.2 built for SITL (../shared/sitl), a motorboat, one instance per
test on its own ports (``-I``). CI makes these mandatory (``USVMISSION_REQUIRE_SHARED``).

What is checked is what a user meets: the committed paper mission (its fence included) uploads, reads back and
takes its parameters as the first thing after boot; a short mission on the demo chart flies to completion with
every reported position in navigable water by the chart, fence enabled; a second mission in the same session is
planned from where the boat is and flies too; a fence that would crash the autopilot is never sent; uploads
survive a lossy radio link on the SITL's own UDP output.
"""

from __future__ import annotations

import tempfile
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import pytest
import shapely

from tests.conftest import DEMO_CHART, ROOT, ardurover, sitl_instance
from usvmission.vessel import VesselProfile

pytestmark = [pytest.mark.sitl, pytest.mark.ardupilot]

PAPER_PLAN = ROOT / "missions" / "paper" / "paper.plan"
HOME = (21.83, 112.663)


@pytest.fixture
def sitl() -> Iterator[object]:
    """A fresh ArduPilot motorboat at the paper's start, 50x real time."""
    ardurover()
    from usvmission.sim import ardupilot

    sim = ardupilot.start(*HOME, speedup=50, instance=sitl_instance(), workdir=Path(tempfile.mkdtemp()))
    try:
        yield sim
    finally:
        sim.stop()


def short_spec(tmp_path: Path, start: tuple[float, float] = HOME) -> Path:
    """A mission of about 4.5 km on the demo chart: start, one task, goal (a turn at the task)."""
    spec = tmp_path / "short.toml"
    spec.write_text(f'''name = "short"
charts = ["{DEMO_CHART}"]
[grid]
hex_side = "100 m"
[start]
lat = {start[0]}
lon = {start[1]}
[[task]]
name = "t1"
lat = 21.81
lon = 112.675
[goal]
lat = 21.80
lon = 112.69
''')
    return spec


def test_paper_mission_uploads_reads_back_and_sets_params_right_after_boot(sitl, capsys) -> None:  # type: ignore[no-untyped-def]
    """The README's example, fence and all, as the vehicle's first client: verified, parameters read back."""
    from usvmission.cli.main import main

    assert main(["upload", "--connect", sitl.url, str(PAPER_PLAN), "--set-params", "--json"]) == 0
    import json

    out = json.loads(capsys.readouterr().out)
    assert out["verified"] and out["uploaded"]["fence"] >= 60 and out["uploaded"]["mission"] == 20
    assert out["params"]["FENCE_ENABLE"] == 1 and out["params"]["WP_RADIUS"] == 10
    assert "PANIC" not in sitl.output()


def test_monitor_of_a_vehicle_that_holds_no_mission_is_one_line(sitl, capsys) -> None:  # type: ignore[no-untyped-def]
    """A fresh Rover holds its home alone (seq 0): monitor said so with an IndexError traceback before."""
    from usvmission.cli.main import main

    assert main(["monitor", "--connect", sitl.url, "--until-complete", "--timeout-s", "60"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert [line for line in err if line.startswith("error:")] == [
        "error: MonitorError: the vehicle holds no mission to monitor: upload one and start it (usvmission start)"]


def test_a_fence_the_vehicle_cannot_hold_is_never_sent(sitl) -> None:  # type: ignore[no-untyped-def]
    """
    24 + 59 vertices (672 bytes: the real SITL dies on it) are refused before sending, naming the bytes; told the
    vehicle has more storage, the upload goes, the autopilot dies, and the error says it went silent.
    """
    from dataclasses import replace

    from usvmission.errors import MissionLimitError, VehicleSilent
    from usvmission.mission.fencestore import FenceStorage
    from usvmission.mission.items import Mission
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.preflight import VehicleLimits
    from usvmission.vehicle.transfer import upload_and_verify

    fence = ring_fence([24, 59])
    mission = Mission(*HOME, (), fence)
    with MavlinkLink(sitl.url) as link:
        link.connect(timeout_s=30)
        with pytest.raises(MissionLimitError, match="needs 672 bytes.*holds 671"):
            upload_and_verify(link.port(), mission, rally=False, readiness=link)
        roomy = replace(VehicleLimits(), fence_storage=FenceStorage(capacity_bytes=1024))
        t0 = time.monotonic()
        with pytest.raises(VehicleSilent, match="stopped answering during the fence .*not even a heartbeat"):
            upload_and_verify(link.port(), replace(mission, items=()), rally=False, readiness=link, limits=roomy)
        assert time.monotonic() - t0 < 40
    assert "PANIC: Fence corrupt" in sitl.output()


def ring_fence(sizes: list[int]):  # type: ignore[no-untyped-def]
    """An inclusion ring, then exclusion rings, round the paper's start."""
    import math

    from usvmission.mission.items import MissionItem, renumber, to_e7
    from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType

    items = []
    for k, n in enumerate(sizes):
        cmd = MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION if k == 0 else MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION
        r, cx = (0.02, HOME[1]) if k == 0 else (0.001, HOME[1] + 0.005 * k)
        for j in range(n):
            a = 2 * math.pi * j / n
            items.append(MissionItem(0, MavFrame.GLOBAL, cmd, autocontinue=0, param1=float(n),
                                     x=to_e7(HOME[0] + r * math.sin(a)), y=to_e7(cx + r * math.cos(a))))
    return renumber(items, MissionType.FENCE)


def test_short_mission_then_a_second_planned_from_the_boat(sitl, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """
    Plan, upload (fence enabled), start, monitor to completion: every position in navigable water by the chart.
    Then the second mission of the session is planned from the vehicle's position and flies too; the first
    mission's plan is refused by start from there (the boat is at its end, not its start).
    """
    from usvmission.charts.reader import read_chart
    from usvmission.charts.watch import DangerWatch
    from usvmission.errors import StartRefused
    from usvmission.mission.export import mission_from_plan
    from usvmission.mission.items import MissionParams
    from usvmission.planner import plan
    from usvmission.spec import load_spec
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import (
        StartCheck,
        monitor_mission,
        start_mission,
        vehicle_position,
    )
    from usvmission.vehicle.transfer import upload_and_verify

    first = plan(load_spec(short_spec(tmp_path)))
    watch = DangerWatch(read_chart(DEMO_CHART), first.spec.vessel)
    with MavlinkLink(sitl.url) as link:
        link.connect(timeout_s=30)
        tracks = []
        spec = first.spec
        for k in range(2):
            if k == 1:  # the first plan again, from its end: the vehicle would sail straight back over the chart
                again, _ = mission_from_plan(first, MissionParams())
                assert upload_and_verify(link.port(), again, readiness=link).verified
                with pytest.raises(StartRefused, match=r"the boat is \d+ m from the mission's start"):
                    start_mission(link, check=StartCheck(expected=again))
            result = first if k == 0 else plan(spec)
            mission, _ = mission_from_plan(result, MissionParams())
            assert upload_and_verify(link.port(), mission, readiness=link).verified
            for name, value in mission.vehicle_params.items():
                assert abs(link.set_param(name, value) - value) < 1e-3
            start_mission(link, ready_timeout_s=60, check=StartCheck(expected=mission))
            mon = monitor_mission(link, mission=mission, depth_at=watch.charted_depth)
            assert mon.completed and len(mon.reached) == mon.waypoints == len(mission.waypoints())
            tracks.append(mon.track)
            lat, lon = vehicle_position(link) or (0.0, 0.0)
            spec = result.spec.from_position(lat, lon)
            spec = type(spec)(**{**spec.__dict__, "tasks": (), "goal": first.spec.tasks[0]})
    chart = read_chart(DEMO_CHART)
    land = shapely.union_all(chart.layer("LNDARE").of_dimension(2).geometries)
    depare = chart.layer("DEPARE")
    drval1 = depare.attributes["DRVAL1"]
    deep = shapely.union_all([g for g, d in zip(depare.geometries, drval1) if d >= first.spec.vessel.required_depth_m])
    for track in tracks:
        assert len(track) > 50
        outside = [(la, lo, watch(la, lo)) for _, la, lo in track if watch(la, lo)]
        assert not outside, outside[:3]
        # and straight from the chart's own features, not through our navigable-water model
        lon, lat = [lo for _, _, lo in track], [la for _, la, _ in track]
        assert not shapely.contains_xy(land, lon, lat).any()
        assert shapely.contains_xy(deep, lon, lat).all()


def test_uploads_through_a_lossy_radio_link(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """
    Three seeds of 20 % loss, 5 % duplicates and 5 % reordering on SITL's SERIAL1 UDP: verified each time.

    Once in CI (two workers) and once in 46 local runs (beside three busy loops) the SITL
    stopped answering mission requests on SERIAL1 for the rest of a read-back (15 s and more) while its STATUSTEXT
    kept coming: the transfer then fails with its LinkTimeout, as it must (the cause is not known: a relay held
    up for 5 s does not do it). The test then uploads once more, as a user would, and requires that verified: what
    it proves is that a mission uploaded through the lossy link is stored item for item.
    """
    ardurover()
    from usvmission.errors import LinkTimeout
    from usvmission.mission.files import read_mission_file
    from usvmission.sim import ardupilot
    from usvmission.sim.relay import Loss, LossyRelay
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.transfer import upload_and_verify

    mission = read_mission_file(PAPER_PLAN)
    for seed in range(3):
        relay = LossyRelay(None, Loss(0.2, 0.05, 0.05), seed=seed, max_seconds=300)
        vehicle_side = relay.veh_sock.getsockname()[1]
        sim = ardupilot.start(*HOME, speedup=10, instance=sitl_instance(), workdir=tmp_path / f"s{seed}",
                              serial1=f"udpclient:127.0.0.1:{vehicle_side}")
        primary = sim.serial0_client()  # the simulation starts only once SERIAL0 has a client
        try:
            with MavlinkLink(f"udpout:127.0.0.1:{relay.port}") as link:
                link.connect(timeout_s=30)
                t0 = time.monotonic()
                try:
                    report = upload_and_verify(link.port(), mission, readiness=link)
                except LinkTimeout as exc:
                    quiet = time.monotonic() - relay.heard_s["down"]
                    with capsys.disabled():
                        print(f"\nseed {seed}: {exc}; the vehicle side sent {quiet:.1f} s ago; relay {relay.stats}; "
                              "uploading again")
                    report = upload_and_verify(link.port(), mission, readiness=link)
                assert report.verified, seed
                assert time.monotonic() - t0 < 180
            assert relay.stats["dropped"] > 0 and relay.stats["duplicated"] > 0
            assert relay.stats["vehicle_moves"] == 0  # one vehicle on the far side all along
        finally:
            primary.close()
            sim.stop()
            relay.close()


def test_a_survey_flies_with_every_position_in_navigable_water(sitl, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """A survey of about 400 x 330 m beside the start, laid by `usvmission survey`, flown to its end on the SITL."""
    import json

    from usvmission.charts.reader import read_chart
    from usvmission.charts.watch import DangerWatch
    from usvmission.cli.main import main
    from usvmission.mission.files import read_mission_file
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import StartCheck, monitor_mission, start_mission
    from usvmission.vehicle.transfer import upload_and_verify
    from usvmission.vessel import VesselProfile

    area = tmp_path / "box.geojson"
    ring = [[112.6635, 21.8265], [112.6670, 21.8265], [112.6670, 21.8295], [112.6635, 21.8295], [112.6635, 21.8265]]
    area.write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    out = tmp_path / "survey"
    assert main(["survey", str(area), str(DEMO_CHART), "--line-spacing-m", "60", "--from", f"{HOME[0]},{HOME[1]}",
                 "-o", str(out), "--json"]) == 0
    lines = json.loads(capsys.readouterr().out)["survey"][0]["lines"]
    mission = read_mission_file(str(out / "box.plan"))
    watch = DangerWatch(read_chart(DEMO_CHART), VesselProfile())
    with MavlinkLink(sitl.url) as link:
        link.connect(timeout_s=30)
        assert upload_and_verify(link.port(), mission, readiness=link).verified
        start_mission(link, ready_timeout_s=60, check=StartCheck(expected=mission))
        mon = monitor_mission(link, mission=mission, depth_at=watch.charted_depth)
    assert lines >= 5 and mon.completed and len(mon.reached) == len(mission.waypoints())
    assert len(mon.track) > 50
    outside = [(la, lo, watch(la, lo)) for _, la, lo in mon.track if watch(la, lo)]
    assert not outside, outside[:3]
    _assert_in_charted_water(mon.track)
    _assert_near_the_judged_paths(mission, mon.track)


def _assert_near_the_judged_paths(mission, track) -> None:  # type: ignore[no-untyped-def]
    """Every position the SITL reported lies within the arrived radius of a path `check` judged: the polyline or a
    turn as sailed at the vessel's turn radius (issue 32); the distances are printed for the README."""
    import numpy as np

    from usvmission.cli.check import sail_params
    from usvmission.geo import metric_frame
    from usvmission.mission.geometry import sailed_points
    from usvmission.routing.check import SAILED_OFF_M
    from usvmission.routing.sailed import sailed_path

    pts, _, _ = sailed_points(mission)
    frame = metric_frame(pts[0][1], pts[0][0])
    xy = np.column_stack(frame.to_xy([p[1] for p in pts], [p[0] for p in pts]))
    sail = sail_params(mission, VesselProfile())
    judged = [xy] + [sailed_path(xy, replace(sail, arrived_radius_m=r))[0] for r in (sail.arrived_radius_m, SAILED_OFF_M)]
    flown = np.array([frame.to_xy(o, a) for _, a, o in track], dtype=float).reshape(-1, 2)
    d = np.min([shapely.distance(shapely.linestrings(p), shapely.points(flown)) for p in judged], axis=0)
    print(f"\nsurvey flown on the SITL against the paths check judged: mean {d.mean():.1f} m, worst {d.max():.1f} m")
    assert d.max() <= sail.arrived_radius_m


def _assert_in_charted_water(track) -> None:  # type: ignore[no-untyped-def]
    """Every position off the demo chart's land and in depth for the default vessel, straight from the chart's own
    LNDARE and DEPARE features, not through our navigable-water model."""
    from usvmission.charts.reader import read_chart
    from usvmission.vessel import VesselProfile

    chart = read_chart(DEMO_CHART)
    land = shapely.union_all(chart.layer("LNDARE").of_dimension(2).geometries)
    depare = chart.layer("DEPARE")
    deep = shapely.union_all([g for g, d in zip(depare.geometries, depare.attributes["DRVAL1"])
                              if d >= VesselProfile().required_depth_m])
    lon, lat = [lo for _, _, lo in track], [la for _, la, _ in track]
    assert not shapely.contains_xy(land, lon, lat).any() and shapely.contains_xy(deep, lon, lat).all()


def test_a_survey_split_over_the_item_limit_flies_part_after_part(sitl, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """
    The same survey with the relay switched on along each line and a 14-item limit: the parts, uploaded and
    flown one after another on the SITL, each complete, each starts where the last ended, all in the water.
    """
    import json

    from usvmission.charts.reader import read_chart
    from usvmission.charts.watch import DangerWatch
    from usvmission.cli.main import main
    from usvmission.mission.files import read_mission_file
    from usvmission.mission.mavenums import MavCmd
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import StartCheck, monitor_mission, start_mission
    from usvmission.vehicle.transfer import upload_and_verify
    from usvmission.vessel import VesselProfile

    area = tmp_path / "box.geojson"
    ring = [[112.6635, 21.8265], [112.6670, 21.8265], [112.6670, 21.8295], [112.6635, 21.8295], [112.6635, 21.8265]]
    area.write_text(json.dumps({"type": "Polygon", "coordinates": [ring]}))
    out = tmp_path / "survey"
    assert main(["survey", str(area), str(DEMO_CHART), "--line-spacing-m", "60", "--from", f"{HOME[0]},{HOME[1]}",
                 "--item-limit", "14", "--line-start", "DO_SET_RELAY,0,1", "--line-end", "DO_SET_RELAY,0,0",
                 "-o", str(out), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    parts = [read_mission_file(str(out / f"box-{k}.plan")) for k in range(1, len(report["missions"]) + 1)]
    assert len(parts) >= 2 and all(len(m.items) <= 14 for m in parts)
    watch = DangerWatch(read_chart(DEMO_CHART), VesselProfile())
    ends = []
    with MavlinkLink(sitl.url) as link:
        link.connect(timeout_s=30)
        for k, mission in enumerate(parts):
            relays = [it for it in mission.items if it.command == MavCmd.DO_SET_RELAY]
            assert relays and relays[-1].param2 == 0, k  # each part leaves the sensor off
            assert upload_and_verify(link.port(), mission, readiness=link).verified, k
            start_mission(link, ready_timeout_s=60, check=StartCheck(expected=mission))
            mon = monitor_mission(link, mission=mission, depth_at=watch.charted_depth)
            assert mon.completed and len(mon.reached) == len(mission.waypoints()), k
            outside = [(la, lo) for _, la, lo in mon.track if watch(la, lo)]
            assert not outside, (k, outside[:3])
            _assert_in_charted_water(mon.track)
            ends.append(mon.track[-1][1:])
    for (la, lo), nxt in zip(ends[:-1], parts[1:]):  # the next part's home is where the boat stopped
        assert abs(la - nxt.home_lat_deg) < 2e-4 and abs(lo - nxt.home_lon_deg) < 2e-4
