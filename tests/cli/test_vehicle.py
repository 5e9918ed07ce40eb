"""`upload` (spec, .plan, --set-params, --backend mavsdk) and `download` against the simulated boat."""

from __future__ import annotations

import json
from pathlib import Path

from tests.conftest import ROOT
from tests.simboat import start_boat
from usvmission.cli.main import main
from usvmission.mission.formats.qgc_plan import read_plan
from usvmission.mission.mavenums import MissionType


def test_upload_spec_set_params_then_download(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """A spec is planned, uploaded and verified, parameters set and read back; download gives the same waypoints."""
    vehicle, port = start_boat()
    url = f"udpout:127.0.0.1:{port}"
    try:
        assert main(["upload", "--connect", url, str(ROOT / "missions" / "paper.toml"), "--set-params", "--json"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["verified"] and data["uploaded"]["mission"] == len(vehicle.stored[MissionType.MISSION])
        assert data["params"]["WP_RADIUS"] == 10.0 and vehicle.params["WP_RADIUS"] == 10.0
        out = tmp_path / "back.plan"
        assert main(["download", "--connect", url, "-o", str(out)]) == 0
        back = read_plan(out)
        stored = vehicle.stored[MissionType.MISSION]
        assert [(it.x, it.y) for it in back.items[1:]] == [(it.x, it.y) for it in stored[1:]]
        assert len(back.fence) == len(vehicle.stored[MissionType.FENCE]) > 0 and len(back.rally) == 1
    finally:
        vehicle.stop()


def test_upload_plan_with_mavsdk_backend(capsys) -> None:  # type: ignore[no-untyped-def]
    """--backend mavsdk uploads the committed paper .plan through MAVSDK's MissionRaw."""
    vehicle, port = start_boat()
    try:
        plan = ROOT / "missions" / "paper" / "paper.plan"
        assert main(["upload", "--connect", f"udpout:127.0.0.1:{port}", str(plan), "--backend", "mavsdk"]) == 0
        out = capsys.readouterr().out
        assert "through MAVSDK and verified" in out and "[" not in out  # verified; MAVSDK log lines silenced
        assert len(vehicle.stored[MissionType.MISSION]) == len(read_plan(plan).items)
    finally:
        vehicle.stop()


def test_export_writes_param_file_and_upload_sets_it(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """export writes NAME.param beside NAME.plan; `upload NAME.plan --set-params` sets exactly those and reads them back."""
    plan = tmp_path / "m.plan"
    assert main(["export", str(ROOT / "missions" / "paper" / "paper.plan"), "--format", "plan", "-o", str(plan)]) == 0
    assert (tmp_path / "m.param").exists() and "m.param" in capsys.readouterr().out
    vehicle, port = start_boat()
    try:
        assert main(["upload", "--connect", f"udpout:127.0.0.1:{port}", str(plan), "--set-params", "--json"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["params"] == {"FENCE_ACTION": 2.0, "FENCE_ENABLE": 1.0, "FENCE_TYPE": 4.0, "TURN_RADIUS": 10.0,
                                  "WP_RADIUS": 10.0, "WP_SPEED": 2.5}
        assert vehicle.params["WP_RADIUS"] == 10.0 and vehicle.params["FENCE_ENABLE"] == 1.0
    finally:
        vehicle.stop()


def test_set_params_without_a_param_file_says_so(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """No NAME.param: one line naming the file it looked for, exit 1, nothing sent."""
    plan = tmp_path / "m.plan"
    plan.write_text((ROOT / "missions" / "paper" / "paper.plan").read_text())
    assert main(["upload", "--connect", "udpout:127.0.0.1:9", str(plan), "--set-params"]) == 1
    err = capsys.readouterr().err.strip()
    assert "m.param does not exist" in err and "\n" not in err


def test_invalid_item_is_neither_exported_nor_uploaded(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """A .plan with latitude 123: export and upload both stop with one line naming the item; nothing is written."""
    src = json.loads((ROOT / "missions" / "paper" / "paper.plan").read_text())
    src["mission"]["items"][3]["params"][4] = 123.0
    bad = tmp_path / "bad.plan"
    bad.write_text(json.dumps(src))
    assert main(["export", str(bad), "--format", "waypoints", "-o", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert "mission item 4: latitude 123 is outside -90..90" in err  # seq 4: a .plan keeps home outside its items and not (tmp_path / "out.waypoints").exists()
    vehicle, port = start_boat()
    try:
        before = list(vehicle.stored[MissionType.MISSION])
        assert main(["upload", "--connect", f"udpout:127.0.0.1:{port}", str(bad)]) == 1
        assert "latitude 123" in capsys.readouterr().err and vehicle.stored[MissionType.MISSION] == before
    finally:
        vehicle.stop()


def test_upload_no_fence_warns_of_waypoints_outside_the_fence_the_vehicle_holds(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Issue 30: the paper mission's fence on the vehicle, then a mission north of it sent with --no-fence: a
    warning naming how many waypoints and the first one, and the upload itself still verified; inside, no warning."""
    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.items import Mission, renumber, waypoint

    def plan_of(name: str, dlat: float) -> Path:
        pts = [waypoint(21.83 + dlat * k, 112.663, 0.0, 5.0) for k in range(6)]
        path = tmp_path / name
        write_plan(Mission(21.83, 112.663, renumber(pts, MissionType.MISSION)), path)
        return path

    vehicle, port = start_boat(speedup=20)
    try:
        url = f"udpout:127.0.0.1:{port}"
        assert main(["upload", "--connect", url, str(ROOT / "missions" / "paper" / "paper.plan")]) == 0
        capsys.readouterr()
        assert main(["upload", "--connect", url, str(plan_of("near.plan", 0.00002)), "--no-fence"]) == 0
        assert "outside the fence" not in capsys.readouterr().err
        assert main(["upload", "--connect", url, str(plan_of("far.plan", 0.01)), "--no-fence"]) == 0
        err = capsys.readouterr().err
        assert "waypoint(s) lie outside the fence the vehicle already holds (first: item " in err
    finally:
        vehicle.stop()


def test_upload_with_chart_warns_of_a_fence_that_lets_in_land(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Issue 30: a .plan drawn elsewhere whose fence (a box over the demo chart) takes in its islands: upload --chart
    says how much charted land the boat could reach, once; the committed paper plan's fence (ours) gets no warning."""
    import numpy as np

    from tests.conftest import DEMO_CHART
    from usvmission.mission.export import fence_items
    from usvmission.mission.fence import Fences
    from usvmission.mission.formats.qgc_plan import write_plan
    from usvmission.mission.items import Mission, renumber, waypoint

    box = np.array([(112.52, 21.52), (112.98, 21.52), (112.98, 21.98), (112.52, 21.98)])
    pts = [waypoint(21.83, 112.663, 0.0, 5.0), waypoint(21.84, 112.663, 0.0, 5.0)]
    path = tmp_path / "box.plan"
    write_plan(Mission(21.83, 112.663, renumber(pts, MissionType.MISSION), fence_items(Fences((box,), ()))), path)
    vehicle, port = start_boat(speedup=20)
    try:
        url = f"udpout:127.0.0.1:{port}"
        assert main(["upload", "--connect", url, str(path), "--chart", str(DEMO_CHART)]) == 0
        err = capsys.readouterr().err
        assert err.count("m^2 of charted land (LNDARE)") == 1
        assert main(["upload", "--connect", url, str(ROOT / "missions" / "paper" / "paper.plan"), "--chart",
                     str(DEMO_CHART)]) == 0
        assert "charted land" not in capsys.readouterr().err
    finally:
        vehicle.stop()


def test_a_second_sim_on_a_port_in_use_is_refused(capsys) -> None:  # type: ignore[no-untyped-def]
    """Issue 31: a second `sim` on a UDP port a first one holds (pymavlink binds with SO_REUSEADDR, so it used to
    start silently and share the port): one line, exit 1."""
    import socket

    first = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    first.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as pymavlink's udpin does
    first.bind(("127.0.0.1", 0))
    port = first.getsockname()[1]
    try:
        assert main(["sim", "--home", "21.83,112.663", "--connect", f"udpin:127.0.0.1:{port}"]) == 1
    finally:
        first.close()
    line = capsys.readouterr().err.strip()
    assert line == (f"error: InputError: --connect udpin:127.0.0.1:{port}: UDP port {port} is already in use (another "
                    "sim or ground station listens there): stop it or choose another port")


def test_a_tcp_vehicle_that_accepts_but_never_answers_is_opened_again() -> None:
    """A TCP server that accepts a first connection and never serves it, then serves the next (a fresh TCP link to
    the SITL got no heartbeat twice under load): the command's link opens the connection again and reaches it."""
    import argparse
    import socket
    import threading
    import time

    from pymavlink.dialects.v20 import ardupilotmega as mavlink2

    from usvmission.cli import vehicle as cli_vehicle

    server = socket.socket()
    server.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    server.bind(("127.0.0.1", 0))
    server.listen(4)
    port = server.getsockname()[1]
    accepted: list[socket.socket] = []
    stop = threading.Event()

    def serve() -> None:
        mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)
        beat = mav.heartbeat_encode(mavlink2.MAV_TYPE_SURFACE_BOAT, mavlink2.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 0,
                                    mavlink2.MAV_STATE_STANDBY).pack(mav)
        server.settimeout(0.2)
        while not stop.is_set():
            try:
                conn, _ = server.accept()
                accepted.append(conn)
            except OSError:
                pass
            if len(accepted) >= 2:  # the first stays silent; the second gets a heartbeat every 0.2 s
                try:
                    accepted[1].sendall(beat)
                except OSError:
                    return
                time.sleep(0.2)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        args = argparse.Namespace(connect=f"tcp:127.0.0.1:{port}", timeout_s=12.0, sysid=None, signing_key=None)
        link = cli_vehicle.open_link(args)
        try:
            assert link.vehicle is not None and link.vehicle.system == 1 and len(accepted) >= 2
        finally:
            link.close()
    finally:
        stop.set()
        thread.join(timeout=5)
        for conn in accepted:
            conn.close()
        server.close()


def test_a_tcp_vehicle_that_refuses_is_tried_again_until_it_listens_or_the_timeout(capsys) -> None:  # type: ignore[no-untyped-def]
    """
    ArduPilot's SITL closes its TCP listener while a ground station is connected and opens it again once it notices
    that one left: `monitor` run right after `start` was refused ("Connection refused") and gave up at once under
    load. A vehicle that starts listening 1.5 s later is reached; one that never listens gets one line naming the
    refusal and how long it was tried.
    """
    import argparse
    import socket
    import threading
    import time

    from pymavlink.dialects.v20 import ardupilotmega as mavlink2

    from usvmission.cli import vehicle as cli_vehicle

    probe = socket.socket()
    probe.bind(("127.0.0.1", 0))
    port = probe.getsockname()[1]
    probe.close()  # nothing listens there now
    stop = threading.Event()
    served: list[socket.socket] = []

    def listen_later() -> None:
        time.sleep(1.5)
        server = socket.create_server(("127.0.0.1", port))
        served.append(server)
        server.settimeout(0.2)
        mav = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)
        beat = mav.heartbeat_encode(mavlink2.MAV_TYPE_SURFACE_BOAT, mavlink2.MAV_AUTOPILOT_ARDUPILOTMEGA, 0, 0,
                                    mavlink2.MAV_STATE_STANDBY).pack(mav)
        conn = None
        while not stop.is_set():
            if conn is None:
                try:
                    conn, _ = server.accept()
                    served.append(conn)
                except OSError:
                    continue
            try:
                conn.sendall(beat)
            except OSError:
                return
            time.sleep(0.2)

    thread = threading.Thread(target=listen_later, daemon=True)
    thread.start()
    t0 = time.monotonic()
    try:
        link = cli_vehicle.open_link(argparse.Namespace(connect=f"tcp:127.0.0.1:{port}", timeout_s=10.0, sysid=None,
                                                        signing_key=None))
        try:
            assert link.vehicle is not None and link.vehicle.system == 1 and time.monotonic() - t0 >= 1.4
        finally:
            link.close()
    finally:
        stop.set()
        thread.join(timeout=5)
        for sock in served:
            sock.close()
    # never listening: one line, after the timeout
    assert main(["download", "--connect", f"tcp:127.0.0.1:{port}", "--timeout-s", "1.5", "-o", "/dev/null"]) == 1
    line = capsys.readouterr().err.strip()
    assert line.startswith(f"error: LinkError: cannot open tcp:127.0.0.1:{port}: Connection refused (tried for 1.5 s)"), line
