"""
Every path in the error tree, as a user meets it on the command line: one line `error: Kind: cause`, exit 1,
the file or option named, the cause said, and no Python in it (no tracebacks, type names or repr noise).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import shapely

from tests.conftest import DEMO_CHART, ROOT
from tests.simboat import start_boat
from usvmission import errors
from usvmission.cli.main import main
from usvmission.sim.demo import free_udp_port

PYTHON_TERMS = ("Traceback", "NoneType", "__init__", "keyword argument", "invalid literal", "object at 0x",
                "supported: a str", "KeyError", "TypeError", "ValueError", "<class", "errno", "Errno")
PLAN = ROOT / "missions" / "paper" / "paper.plan"


def run(capsys, argv: list[str]) -> str:  # type: ignore[no-untyped-def]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 1, (argv, err)
    lines = [ln for ln in err.splitlines() if not ln.startswith("warning: ")]
    assert len(lines) == 1, err
    assert not any(term in lines[0] for term in PYTHON_TERMS), lines[0]
    return lines[0]


def write_gpkg(path: Path, layers: dict[str, list[tuple[shapely.Geometry, dict[str, float]]]]) -> Path:
    import pyogrio.raw

    for name, feats in layers.items():
        keys = sorted({k for _, a in feats for k in a})
        pyogrio.raw.write(str(path), shapely.to_wkb(np.array([g for g, _ in feats], dtype=object)),
                          [np.array([a.get(k, math.nan) for _, a in feats]) for k in keys], keys, layer=name,
                          driver="GPKG", geometry_type="Unknown", crs="EPSG:4326", append=path.exists())
    return path


def basin_chart(tmp: Path) -> Path:
    sea = shapely.box(0.0, 0.0, 0.1, 0.1)
    ring = shapely.Point(0.05, 0.05).buffer(0.03).difference(shapely.Point(0.05, 0.05).buffer(0.02))
    return write_gpkg(tmp / "basin.gpkg", {"M_COVR": [(sea, {"CATCOV": 1})], "DEPARE": [(sea, {"DRVAL1": 10.0})],
                                           "LNDARE": [(ring, {})]})


def spec_with(tmp: Path, old: str, new: str) -> str:
    text = (ROOT / "missions" / "paper.toml").read_text().replace('"../charts/demo"', f'"{DEMO_CHART}"')
    path = tmp / "s.toml"
    path.write_text(text.replace(old, new, 1))
    return str(path)


def corrupt_ais(tmp: Path) -> Path:
    lines = (ROOT / "tests" / "data" / "ais" / "nmea_data_sample.txt").read_text().splitlines()[:6]
    lines[2] = lines[2][:-1] + ("0" if lines[2][-1] != "0" else "1")  # one checksum digit off
    path = tmp / "corrupt.nmea"
    path.write_text("\n".join(lines) + "\n")
    return path


def bad_plan(tmp: Path, edit: Callable[[dict], None]) -> str:  # type: ignore[type-arg]
    data = json.loads(PLAN.read_text())
    edit(data)
    path = tmp / "bad.plan"
    path.write_text(json.dumps(data))
    return str(path)


OFFLINE = [  # (error class, argv builder, words the line must hold)
    (errors.TideFileError, lambda t: ["route", str(DEMO_CHART), "--from", "21.83,112.663", "--to", "21.66,112.75",
                                      "--tide", str(t / "none.json"), "--depart", "2026-12-21T14:30Z"],
     ["cannot read tide file", "none.json"]),
    (errors.TideDatumError, lambda t: ["route", str(DEMO_CHART), "--from", "21.83,112.663", "--to", "21.66,112.75",
                                       "--tide", str(ROOT / "charts" / "tides" / "point-harrington.json"),
                                       "--depart", "2026-12-21T14:30Z"],
     ["does not say its sounding datum (DSPM SDAT)", "a tide cannot be put on it"]),
    (errors.CurrentError, lambda t: ["route", str(DEMO_CHART), "--from", "21.83,112.663", "--to", "21.664787,112.753098",
                                     "--no-cache", "--current", "5@0"],
     ["a current of 5.00 m/s", "the boat (2.5 m/s)"]),
    (errors.TideError, lambda t: ["route", str(DEMO_CHART), "--from", "21.83,112.663", "--to", "21.66,112.75",
                                  "--tide", str(ROOT / "charts" / "tides" / "point-harrington.json"),
                                  "--depart", "21 Dec 2026"],
     ["--depart '21 Dec 2026' is not an ISO 8601 time such as 2026-12-21T14:30Z"]),
    (errors.AisFileError, lambda t: ["check", str(PLAN), str(DEMO_CHART), "--ais", str(corrupt_ais(t))],
     ["corrupt.nmea line 3: bad checksum"]),
    (errors.AisFileError, lambda t: ["check", str(PLAN), "--ais", str(t / "none.nmea")], ["none.nmea", "cannot read the AIS file"]),
    (errors.AisFeedError, lambda t: ["bridge", "--connect", "udpout:127.0.0.1:9", "--ais", "udp:host:port:x"],
     ["--ais 'udp:host:port:x' is not an AIS source", "udp:PORT"]),
    (errors.InputError, lambda t: ["bridge", "--connect", "udpout:127.0.0.1:9", "--ais", "udp:10110", "--cpa-m", "0"],
     ["--cpa-m 0", "more than 0"]),
    (errors.UsvMissionError, lambda t: ["check", str(PLAN)], ["check needs CHART...", "--ais FILE"]),
    (errors.ResumeError, lambda t: ["resume", "--connect", "udpout:127.0.0.1:9", "--plan", str(PLAN), "--rejoin-m", "-5"],
     ["--rejoin-m -5", "0 or more metres"]),
    (errors.OutsideChartError, lambda t: ["route", str(DEMO_CHART), "--from", "21.95,112.1", "--to", "21.66,112.75"],
     ["start (21.950000, 112.100000) is outside the chart area", "(the charts cover 21.5000 N to 22.0000 N, "
      "112.5000 E to 113.0000 E)"]),
    (errors.FenceError, lambda t: ["plan", spec_with(t, "[tour]", "[mission]\nfence_storage_bytes = 60\n[tour]"),
                                   "-o", str(t / "out")],
     ["no fence within the vehicle's 59 usable bytes of fence storage keeps the charted land out", "fence = false"]),
    (errors.InputError, lambda t: ["upload", "--connect", "udpout:127.0.0.1:9", str(PLAN), "--fence-storage-bytes", "10"],
     ["--fence-storage-bytes 10", "cannot hold one triangle (31 bytes)"]),
    (errors.InputError, lambda t: ["bridge", "--connect", "udpout:127.0.0.1:9", "--nmea-out", "udpout:127.0.0.1:10110",
                                   "--nmea-rate-hz", "0"], ["--nmea-rate-hz 0", "more than 0"]),
    (errors.InputError, lambda t: ["route", str(DEMO_CHART), "--from", "112.663,21.83", "--to", "21.66,112.75"],
     ["--from '112.663,21.83'", "latitude 112.663 is outside -90..90", "swapped?", "--from 21.83,112.663"]),
    (errors.InputError, lambda t: ["route", str(DEMO_CHART), "--from", "95,-122.47", "--to", "21.66,112.75"],
     ["latitude 95 is outside -90..90"]),
    (errors.InputError, lambda t: ["sim", "--home", "21.83;112.663"], ["--home '21.83;112.663'", "LAT,LON"]),
    (errors.InputError, lambda t: ["plan", str(ROOT / "missions" / "paper.toml"), "--hex-side", "50"], ["no unit"]),
    (errors.ChartReadError, lambda t: ["chart", "info", str(t / "missing.000")], ["missing.000", "cannot read chart"]),
    (errors.ChartReadError, lambda t: ["chart", "info", str((t / "bad.000").write_text("x") and t / "bad.000")],
     ["bad.000", "not recognized"]),
    (errors.ChartContentError, lambda t: ["grid", str(write_gpkg(t / "junk.gpkg", {"SOUNDG": [(shapely.Point(1, 2), {})]}))],
     ["junk.gpkg", "not a navigational chart"]),
    (errors.OutsideChartError, lambda t: ["grid", str(DEMO_CHART), "--bbox", "-10,-10,-9,-9"], ["bbox", "outside"]),
    (errors.GridError, lambda t: ["grid", str(DEMO_CHART), "--hex-side", "0 m"], ["hex side", "0"]),
    (errors.BlockedPointError, lambda t: ["route", str(DEMO_CHART), "--from", "21.70,112.736", "--to", "21.83,112.663"],
     ["start", "on land"]),
    (errors.NoPathError, lambda t: ["route", str(basin_chart(t)), "--from", "0.05,0.05", "--to", "0.09,0.09",
                                    "--hex-side", "100 m"], ["no navigable path"]),
    (errors.TourError, lambda t: ["tour", "--matrix", str((t / "m.csv").write_text("0,1\n1\n") and t / "m.csv")],
     ["m.csv", "same number"]),
    (errors.SpecError, lambda t: ["plan", spec_with(t, "seed = 0", "sed = 0")], ["s.toml", "[tour]", "did you mean `seed`?"]),
    (errors.SpecError, lambda t: ["plan", spec_with(t, "[tour]", "[mission]\nitem_limit = 2\n[tour]"),
                                        "-o", str(t / "o")], ["[mission]", "item_limit must be at least 3"]),
    (errors.InvalidItemError, lambda t: ["export", bad_plan(t, lambda d: d["mission"]["items"][1]["params"].__setitem__(5, 500.0)),
                                         "--format", "plan", "-o", str(t / "o")], ["mission item 2", "longitude 500"]),
    (errors.PlanFormatError, lambda t: ["export", bad_plan(t, lambda d: d.__setitem__("groundStation", None)),
                                        "--format", "plan", "-o", str(t / "o")], ["bad.plan", "groundStation is null; expected text"]),
    (errors.PlanFormatError, lambda t: ["export", str((t / "x.plan").write_text("{nope") and t / "x.plan"),
                                        "--format", "plan", "-o", str(t / "o")], ["x.plan", "invalid JSON at line 1"]),
    (errors.LinkError, lambda t: ["upload", "--connect", "foo:bar", str(PLAN)], ["--connect 'foo:bar'", "udpout:HOST:PORT"]),
    (errors.LinkTimeout, lambda t: ["download", "--connect", f"udpout:127.0.0.1:{free_udp_port()}", "--timeout-s", "1",
                                    "-o", str(t / "d.plan")], ["HEARTBEAT", "is the vehicle running?"]),
]


@pytest.mark.parametrize("kind, argv, words", OFFLINE, ids=[f"{k.__name__}-{n}" for n, (k, _, _) in enumerate(OFFLINE)])
def test_error_line(capsys, tmp_path: Path, kind: type, argv: Callable[[Path], list[str]],  # type: ignore[no-untyped-def]
                    words: list[str]) -> None:
    line = run(capsys, argv(tmp_path))
    assert line.startswith(f"error: {kind.__name__}: "), line
    for w in words:
        assert w in line, (w, line)


def test_vehicle_refusals_and_rejections(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """MissionRejected, StartRefused, MonitorError, VehicleRefused, MissionVerifyError, each named and explained."""
    from dataclasses import replace

    vehicle, port = start_boat(fence_max_items=11, ready_after_s=3600)
    url = f"udpout:127.0.0.1:{port}"
    near = tmp_path / "near.waypoints"
    near.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t21.83\t112.663\t0\t1\n"
                    "1\t0\t3\t16\t0\t0\t0\t0\t21.8301\t112.663\t0\t1\n")
    try:
        line = run(capsys, ["upload", "--connect", url, str(PLAN)])
        assert line.startswith("error: MissionRejected: ") and "fence upload" in line and "NO_SPACE" in line
        assert "stores at most 10 fence items" in line and "keeps its current mission" in line
        line = run(capsys, ["start", "--connect", url, "--ready-timeout-s", "2"])
        assert line.startswith("error: StartRefused: ") and "holds no mission" in line
        line = run(capsys, ["monitor", "--connect", url, "--until-complete", "--timeout-s", "20"])  # 1 s: no heartbeat yet, loaded
        assert line.startswith("error: MonitorError: ") and "holds no mission to monitor" in line
        assert main(["upload", "--connect", url, str(near)]) == 0
        line = run(capsys, ["start", "--connect", url, "--plan", str(near), "--ready-timeout-s", "1.5"])
        assert line.startswith("error: VehicleRefused: ") and "PreArm" in line
        original = vehicle._readback
        vehicle._readback = lambda it, mtype: replace(original(it, mtype), x=original(it, mtype).x + 1000)  # type: ignore[method-assign]
        line = run(capsys, ["upload", "--connect", url, str(PLAN), "--no-fence"])
        assert line.startswith("error: MissionVerifyError: ") and "read-back differs" in line and "partial" in line
    finally:
        vehicle.stop()


def test_a_vehicle_that_dies_mid_upload_is_named_silent(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """
    An exactly-full fence crashes ArduPilot (and the simulated boat); refused by default, and with a larger
    --fence-storage-bytes sent, and then the one line says the vehicle went silent, not "10 retries".
    """
    import math as m

    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.items import Mission, MissionItem, renumber, to_e7
    from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType

    fence = []
    for k, n in enumerate((24, 59)):
        cmd = MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION if k == 0 else MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION
        r = 0.02 if k == 0 else 0.002
        fence += [MissionItem(0, MavFrame.GLOBAL, cmd, autocontinue=0, param1=float(n),
                              x=to_e7(21.83 + r * m.sin(2 * m.pi * j / n)), y=to_e7(112.663 + r * m.cos(2 * m.pi * j / n)))
                  for j in range(n)]
    home = MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_WAYPOINT, x=to_e7(21.83), y=to_e7(112.663))
    plan = tmp_path / "full.plan"
    write_plan(Mission(21.83, 112.663, (home,), renumber(fence, MissionType.FENCE)), plan)
    vehicle, port = start_boat()
    url = f"udpout:127.0.0.1:{port}"
    try:
        line = run(capsys, ["upload", "--connect", url, str(plan)])
        assert line.startswith("error: MissionLimitError: the fence needs 672 bytes") and "nothing was sent" in line
        line = run(capsys, ["upload", "--connect", url, str(plan), "--fence-storage-bytes", "1024"])
        assert line.startswith("error: VehicleSilent: the vehicle stopped answering during the fence ")
        assert "not even a heartbeat" in line and vehicle.crashed
    finally:
        vehicle.stop()


def test_a_fence_over_the_storage_is_refused_with_the_vehicles_reason(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """64 + 9 + 10 vertices (674 bytes) sent anyway: the line names "Fence exceeds storage size", sent after the ACK."""
    import math as m

    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.items import Mission, MissionItem, renumber, to_e7
    from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType

    fence = []
    for k, n in enumerate((64, 9, 10)):
        cmd = MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION if k == 0 else MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION
        r = 0.02 if k == 0 else 0.002
        fence += [MissionItem(0, MavFrame.GLOBAL, cmd, autocontinue=0, param1=float(n),
                              x=to_e7(21.83 + r * m.sin(2 * m.pi * j / n)), y=to_e7(112.663 + 0.004 * k + r * m.cos(2 * m.pi * j / n)))
                  for j in range(n)]
    home = MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_WAYPOINT, x=to_e7(21.83), y=to_e7(112.663))
    plan = tmp_path / "over.plan"
    write_plan(Mission(21.83, 112.663, (home,), renumber(fence, MissionType.FENCE)), plan)
    vehicle, port = start_boat()
    try:
        line = run(capsys, ["upload", "--connect", f"udpout:127.0.0.1:{port}", str(plan), "--fence-storage-bytes", "1024"])
        assert line.startswith("error: MissionRejected: vehicle rejected fence upload") and "ERROR" in line
        assert "(Fence exceeds storage size)" in line and "Field Elevation" not in line
        assert "nothing else was sent" in line
    finally:
        vehicle.stop()


def test_every_error_class_is_exercised() -> None:
    """The tree in errors.py has no class this file forgets (add a case when adding an error)."""
    leaves = {c for c in vars(errors).values() if isinstance(c, type) and issubclass(c, errors.UsvMissionError)
              and not any(issubclass(o, c) and o is not c for o in vars(errors).values() if isinstance(o, type))}
    covered = {k for k, _, _ in OFFLINE} | {errors.MissionRejected, errors.MissionVerifyError, errors.VehicleRefused,
                                            errors.MonitorError, errors.StartRefused, errors.VehicleSilent,
                                            errors.MissionLimitError, errors.LinkLost, errors.VehicleAmbiguous,
                                            errors.AmendError}  # amend's, each against a sailing boat: test_amend.py
    assert leaves <= covered, sorted(c.__name__ for c in leaves - covered)


@pytest.mark.parametrize("extra, needle", [
    (["--air-draft-m", "-3"], "air_draft_m must be a finite length >= 0"),
    (["--area", "militery=closed"], "unknown area policy key `militery` (did you mean 'military'?)"),
    (["--area", "military"], "--area 'military' must be KIND=ACTION"),
    (["--area", "military=shut"], "area policy military must be one of closed, avoid, caution, allow"),
])
def test_bad_vessel_and_area_options(capsys, extra: list[str], needle: str) -> None:  # type: ignore[no-untyped-def]
    line = run(capsys, ["route", str(DEMO_CHART), "--from", "21.83,112.663", "--to", "21.664787,112.753098", *extra])
    assert needle in line, line


def test_start_inside_a_closed_area_names_it(capsys) -> None:  # type: ignore[no-untyped-def]
    from tests.conftest import shared_cell

    cell = shared_cell("US4MD81M.000")
    line = run(capsys, ["route", str(cell), "--from", "38.660976,-76.473828", "--to", "38.66158,-76.464669",
                        "--bbox", "-76.50,38.64,-76.44,38.68", "--area", "military=closed", "--area", "entry_restricted=closed"])
    assert "start (38.660976, -76.473828) is not navigable: inside MIPARE 'Naval Research Laboratory" in line, line


def test_a_vehicle_that_closes_the_connection_is_one_linklost_line(capsys) -> None:  # type: ignore[no-untyped-def]
    """A TCP peer that accepts and closes at once (a vehicle process dying as we connect): one LinkLost line, exit 1,
    and none of pymavlink's "EOF on TCP socket" (which it used to print in a spin). The real SITL killed mid-upload
    is tests/sim/test_faults_ardupilot.py."""
    import socket
    import threading

    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    port = server.getsockname()[1]

    def close_at_once() -> None:
        conn, _ = server.accept()
        conn.close()

    threading.Thread(target=close_at_once, daemon=True).start()
    try:
        assert main(["upload", "--connect", f"tcp:127.0.0.1:{port}", str(PLAN), "--timeout-s", "5"]) == 1
    finally:
        server.close()
    out, err = capsys.readouterr()
    line = err.strip()
    assert "\n" not in line and line.startswith(f"error: LinkLost: the link to tcp:127.0.0.1:{port} was lost: ")
    # an EOF, or a reset where our heartbeat was written after the peer closed: both say so
    assert line.endswith(("the vehicle closed the connection (its process ended or it rebooted)",
                          "the connection was reset (the vehicle's process died or it rebooted)"))
    assert "EOF" not in out + err


def test_a_serial_radio_unplugged_mid_download_is_one_linklost_line(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """A serial link (a pseudo-terminal standing in for a USB radio): the vehicle's heartbeats arrive, then the
    device goes away during the download. One LinkLost line, exit 1, no traceback from pyserial."""
    import os
    import threading
    import time

    from pymavlink.dialects.v20 import ardupilotmega as v20

    master, slave = os.openpty()
    path = os.ttyname(slave)
    mav = v20.MAVLink(None, srcSystem=1, srcComponent=1)
    beat = bytes(mav.heartbeat_encode(11, 3, 0, 0, 4).pack(mav))

    def radio() -> None:
        end = time.monotonic() + 1.5
        while time.monotonic() < end:
            os.write(master, beat)
            time.sleep(0.2)
        os.close(master)  # unplugged
        os.close(slave)

    threading.Thread(target=radio, daemon=True).start()
    code = main(["download", "--connect", f"{path},57600", "-o", str(tmp_path / "got.plan")])
    out, err = capsys.readouterr()
    assert code == 1, err
    line = err.strip()
    assert "\n" not in line and line.startswith(f"error: LinkLost: the link to {path},57600 was lost"), line
    assert not (tmp_path / "got.plan").exists()


def test_a_swapped_pair_that_still_parses_is_named_with_the_charts_extent(capsys) -> None:  # type: ignore[no-untyped-def]
    """Issue 31: 60.93,-32.55 is a valid LAT,LON, but the S-64 cell lies at 32.5 S 60.9 E: the refusal gives the
    charts' extent and the swapped pair."""
    from tests.conftest import shared_cell

    cell = shared_cell("GB5X01SW.000")
    assert main(["route", str(cell), "--from", "60.92967,-32.54627", "--to", "-32.51746,60.91114"]) == 1
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith("error: OutsideChartError: start (60.929670, -32.546270) is outside the chart area")
    assert "32.5524 S to 32.5000 S" in line and "swapped? -32.5463,60.9297 (LAT,LON) lies inside them" in line
