"""GPX and RTZ: what we write, independent readers (gpxpy, lxml against the schema) read the same; samples import."""

from __future__ import annotations

from pathlib import Path

import gpxpy
import pytest
from lxml import etree

from tests.conftest import ROOT
from usvmission.cli.main import main
from usvmission.errors import PlanFormatError
from usvmission.mission.files import read_mission_file
from usvmission.mission.formats.gpx import loads as gpx_loads
from usvmission.mission.formats.rtz import read_rtz
from usvmission.mission.routepoints import route_points

PLAN = ROOT / "missions" / "paper" / "paper.plan"
RTZ_DIR = ROOT.parent / "shared" / "reference" / "rtz"


def _rtz_dir() -> Path:
    if not RTZ_DIR.exists():
        pytest.skip(f"{RTZ_DIR} not found: the RTZ schemas live in ../shared/reference/rtz")
    return RTZ_DIR


def test_gpx_written_is_read_by_gpxpy_with_the_same_points(tmp_path: Path) -> None:
    assert main(["export", str(PLAN), "--format", "gpx", "-o", str(tmp_path / "p.gpx")]) == 0
    doc = gpxpy.parse((tmp_path / "p.gpx").read_text())
    ours = route_points(read_mission_file(str(PLAN)))
    theirs = doc.routes[0].points
    assert len(theirs) == len(ours)
    for a, b in zip(ours, theirs):
        assert abs(a.lat_deg - b.latitude) < 1e-7 and abs(a.lon_deg - b.longitude) < 1e-7
    assert "hold 30 s" in " ".join(p.description for p in theirs)


def test_gpx_from_a_spec_carries_the_planned_path_as_a_track(tmp_path: Path) -> None:
    spec = ROOT / "missions" / "paper.toml"
    assert main(["export", str(spec), "--format", "gpx", "-o", str(tmp_path / "s.gpx")]) == 0
    doc = gpxpy.parse((tmp_path / "s.gpx").read_text())
    assert doc.tracks and len(doc.tracks[0].segments[0].points) >= 10
    named = {p.name for p in doc.routes[0].points}
    assert {"1", "2", "3", "4", "5", "6", "7", "8"} <= named  # the task points keep their names


def test_rtz_written_validates_against_the_rtz_1_0_schema(tmp_path: Path) -> None:
    schema = etree.XMLSchema(etree.parse(str(_rtz_dir() / "RTZ_Schema_version_1_0.xsd")))
    assert main(["export", str(PLAN), "--format", "rtz", "-o", str(tmp_path / "p.rtz")]) == 0
    doc = etree.parse(str(tmp_path / "p.rtz"))
    assert schema.validate(doc), schema.error_log
    ns = {"r": "http://www.cirm.org/RTZ/1/0"}
    positions = doc.findall(".//r:waypoint/r:position", ns)
    ours = route_points(read_mission_file(str(PLAN)))
    assert len(positions) == len(ours)
    for a, pos in zip(ours, positions):
        assert abs(a.lat_deg - float(pos.get("lat"))) < 1e-7 and abs(a.lon_deg - float(pos.get("lon"))) < 1e-7
    legs = doc.findall(".//r:waypoint/r:leg", ns)
    assert all(leg.get("geometryType") == "Loxodrome" and float(leg.get("starboardXTD")) > 0 for leg in legs)


@pytest.mark.parametrize("fmt", ["gpx", "rtz"])
def test_round_trip_keeps_positions_holds_and_radii(tmp_path: Path, fmt: str) -> None:
    assert main(["export", str(PLAN), "--format", fmt, "-o", str(tmp_path / f"p.{fmt}")]) == 0
    assert main(["export", str(tmp_path / f"p.{fmt}"), "--format", "plan", "-o", str(tmp_path / "back.plan")]) == 0
    a = route_points(read_mission_file(str(PLAN)))
    b = route_points(read_mission_file(str(tmp_path / "back.plan")))
    assert len(a) == len(b)
    for p, q in zip(a, b):
        assert abs(p.lat_deg - q.lat_deg) < 1e-7 and abs(p.lon_deg - q.lon_deg) < 1e-7
        assert p.hold_s == q.hold_s and p.arrived_radius_m == pytest.approx(q.arrived_radius_m, abs=1e-6)


def test_the_three_sample_routes_import() -> None:
    root = _rtz_dir()
    mandatory = read_rtz(root / "RTZ1.0MandatoryElementsAndAttributes.rtz")
    assert [(p.lat_deg, p.lon_deg) for p in mandatory] == [
        (34.25855, 137.17881667), (22.2433308, -158.686186), (-45.10568333, 150.38398333),
        (-36.93133333, 20.64783333), (-6.95285, -32.8543), (44.55386667, -56.39596667)]  # document order, not ids
    default = read_rtz(root / "DefaultWaypoint.rtz")
    assert default[0].name == "St John's, Newfoundland, Canada" and default[-1].name == "Milford Haven"
    assert all(p.arrived_radius_m == pytest.approx(0.6 * 1852) for p in default)  # inherited from defaultWaypoint
    full = read_rtz(root / "RTZ1.1AllOptionalElementsAndAttributes.rtz")
    doc = etree.parse(str(root / "RTZ1.1AllOptionalElementsAndAttributes.rtz"))
    positions = doc.findall(".//{http://www.cirm.org/RTZ/1/1}waypoint/{http://www.cirm.org/RTZ/1/1}position")
    assert [(p.lat_deg, p.lon_deg) for p in full] == [(float(e.get("lat")), float(e.get("lon"))) for e in positions]
    assert full[0].name == "Hitachi LNG Terminal"


def test_bad_files_name_the_file_and_the_place(tmp_path: Path) -> None:
    bad = tmp_path / "bad.rtz"
    bad.write_text("<route xmlns='http://www.cirm.org/RTZ/1/0'>\n<waypoints><waypoint id='1'>\n</route>")
    with pytest.raises(PlanFormatError, match=r"bad.rtz: line \d"):
        read_rtz(bad)
    wrong = tmp_path / "wrong.rtz"
    wrong.write_text("<gpx/>")
    with pytest.raises(PlanFormatError, match="wrong.rtz: root element"):
        read_rtz(wrong)
    with pytest.raises(PlanFormatError, match="rte/trk"):
        gpx_loads('<gpx xmlns="http://www.topografix.com/GPX/1/1" version="1.1" creator="x"></gpx>', "empty.gpx")
    with pytest.raises(PlanFormatError, match="nope.gpx"):
        gpx_loads("not xml at all <", "nope.gpx")


def test_check_takes_gpx_and_rtz_routes(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    demo = ROOT / "charts" / "demo"
    for fmt in ("gpx", "rtz"):
        assert main(["export", str(PLAN), "--format", fmt, "-o", str(tmp_path / f"p.{fmt}")]) == 0
        capsys.readouterr()
        assert main(["check", str(tmp_path / f"p.{fmt}"), str(demo)]) == 0, capsys.readouterr()


@pytest.mark.parametrize(("text", "needle"), [
    (None, "No such file"),
    (b"\xff\xfe\x00garbage", "not UTF-8"),
    (b'<gpx xmlns="http://www.topografix.com/GPX/1/1" version="1.1" creator="x"><rte><rtept lat="95" lon="1"/>'
     b'<rtept lat="1" lon="1"/></rte></gpx>', "latitude 95 is outside"),
    (b'<gpx xmlns="http://www.topografix.com/GPX/1/1" version="1.1" creator="x"><rte><rtept lat="1" lon="1"/></rte></gpx>',
     "at least two points"),
])
def test_bad_gpx_routes_are_one_line_errors(tmp_path: Path, capsys, text: bytes | None, needle: str) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "r.gpx"
    if text is not None:
        path.write_bytes(text)
    assert main(["check", str(path), str(ROOT / "charts" / "demo")]) == 1
    err = capsys.readouterr().err
    assert needle in err and err.count("\n") == 1 and "Error'" not in err
