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
        assert "through MAVSDK" in capsys.readouterr().out
        assert len(vehicle.stored[MissionType.MISSION]) == len(read_plan(plan).items)
    finally:
        vehicle.stop()
