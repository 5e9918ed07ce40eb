"""``usvmission survey``: a spec of one ``[[survey]]``, planned and written as ``plan`` plans and writes it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import shared_cell
from usvmission.cli.main import main
from usvmission.mission.files import read_mission_file

# Annapolis: the mouth of the Severn, with a shoal and a point of land in the area
ANNAPOLIS = [(38.930, -76.455), (38.930, -76.435), (38.945, -76.435), (38.945, -76.455)]  # as QGC lists corners
OPTS = ["--draft-m", "2", "--hazard-clearance-m", "20"]
MISSION_SUFFIXES = (".plan", ".waypoints", ".param", ".gpx", ".rtz")


def _spec(path: Path, charts: list[str], start: tuple[float, float] | None) -> Path:
    start_table = f"[start]\nlat = {start[0]}\nlon = {start[1]}\n" if start else ""
    corners = ", ".join(f"[{a}, {b}]" for a, b in ANNAPOLIS)
    path.write_text(f"""name = "severn"
charts = {json.dumps(charts)}
[vessel]
draft_m = 2
hazard_clearance_m = 20
{start_table}[[survey]]
name = "severn"
polygon = [{corners}]
line_spacing_m = 40
line_start = "DO_SET_RELAY,0,1"
line_end = "DO_SET_RELAY,0,0"
[mission]
item_limit = 60
""")
    return path


@pytest.mark.parametrize("start", [(38.9300, -76.4300), None], ids=["from", "at-first-line"])
def test_survey_and_plan_of_a_one_survey_spec_write_the_same_mission_files(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], start: tuple[float, float] | None) -> None:
    charts = [str(shared_cell("US5MD1MC.000")), str(shared_cell("US4MD81M.000"))]
    area = tmp_path / "severn.geojson"
    area.write_text(json.dumps({"type": "Polygon", "coordinates": [[[lon, lat] for lat, lon in ANNAPOLIS]]}))
    by_survey, by_plan = tmp_path / "survey", tmp_path / "plan"
    where = ["--from", f"{start[0]},{start[1]}"] if start else []
    assert main(["survey", str(area), *charts, "--line-spacing-m", "40", *OPTS, *where, "--item-limit", "60",
                 "--line-start", "DO_SET_RELAY,0,1", "--line-end", "DO_SET_RELAY,0,0", "-o", str(by_survey)]) == 0
    assert main(["plan", str(_spec(tmp_path / "severn.toml", charts, start)), "-o", str(by_plan)]) == 0
    capsys.readouterr()
    written = sorted(p.name for p in by_survey.iterdir() if p.suffix in MISSION_SUFFIXES)
    assert written == sorted(p.name for p in by_plan.iterdir() if p.suffix in MISSION_SUFFIXES)
    assert len([n for n in written if n.endswith(".plan")]) >= 2  # split over the item limit, as both do
    for name in written:
        assert (by_survey / name).read_bytes() == (by_plan / name).read_bytes(), name
    for plan in sorted(by_survey.glob("*.plan")):  # each part with its own fence and the rally point
        mission = read_mission_file(str(plan))
        assert mission.fence and mission.rally and plan.with_suffix(".param").stat().st_size > 0
    first = read_mission_file(str(by_survey / "severn-1.plan"))
    if start:  # home is where the boat starts; without --from, where the first line (or its run-in) does
        assert (round(first.home_lat_deg, 6), round(first.home_lon_deg, 6)) == start
    report = json.loads((by_survey / "severn.json").read_text())
    assert report["survey"][0]["lines"] > 5 and report["files"]["plan-1"].endswith("severn-1.plan")


def test_a_survey_takes_the_tide_as_plan_does_and_refuses_a_chart_without_a_datum(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from tests.conftest import DEMO_CHART, ROOT

    area = ROOT / "missions" / "survey-demo.geojson"
    out = tmp_path / "out"
    assert main(["survey", str(area), str(DEMO_CHART), "--line-spacing-m", "60", "--tide",
                 str(ROOT / "charts" / "tides" / "tacoma-commencement-bay-sitcum-waterway.json"), "--depart",
                 "2026-12-21T14:30Z", "-o", str(out)]) == 1
    assert "does not say its sounding datum" in capsys.readouterr().err and not out.exists()
    assert main(["survey", str(area), str(DEMO_CHART), "--line-spacing-m", "60", "--depart", "2026-12-21T14:30Z"]) == 1
    assert "--depart needs --tide FILE" in capsys.readouterr().err
