"""Which files are read: exchange sets with CRCs, folders, duplicates, update gaps and old editions."""

from __future__ import annotations

import datetime as dt
import os
import shutil
import zlib
from pathlib import Path

import pytest

from tests.conftest import shared_cell
from usvmission.charts.catalogue import age_notes, find_cells, read_catalogue
from usvmission.charts.reader import read_chart
from usvmission.cli.main import main
from usvmission.errors import ChartReadError


def _link(src: Path, dst: Path) -> Path:
    dst.parent.mkdir(parents=True, exist_ok=True)
    os.symlink(src.resolve(), dst)
    return dst


def test_catalogue_records_match_the_files() -> None:
    root = shared_cell("S64_2_1_1/ENC_ROOT")
    entries = read_catalogue(root / "CATALOG.031")
    cells = [e for e in entries if e.file.endswith(".000")]
    assert len(cells) == 6
    for e in cells:
        assert e.crc == zlib.crc32((root / e.file).read_bytes())
        assert e.bbox is not None and e.bbox[0] < e.bbox[2] and e.bbox[1] < e.bbox[3]
    assert any(e.file == "GBCHAINS.TXT" for e in entries)  # listed, not a cell, not read


def test_crc_mismatch_names_the_file(tmp_path: Path) -> None:
    root = shared_cell("S64_2_1_1/ENC_ROOT")
    copy = tmp_path / "ENC_ROOT"
    shutil.copytree(root, copy)
    target = copy / "GB5X01NE.000"
    data = bytearray(target.read_bytes())
    data[-10] ^= 0xFF
    target.write_bytes(bytes(data))
    with pytest.raises(ChartReadError, match="GB5X01NE.000.*CRC"):
        find_cells([copy])[0]
    (copy / "GB5X01NE.000").unlink()
    with pytest.raises(ChartReadError, match="GB5X01NE.000.*missing"):
        find_cells([copy])[0]


def test_same_cell_twice_is_read_once(tmp_path: Path) -> None:
    cell = shared_cell("US5WA22M.000")
    once = read_chart(cell)
    other = _link(cell, tmp_path / "copy" / "US5WA22M.000")
    for n in (1, 2, 3, 4):
        _link(cell.with_suffix(f".{n:03d}"), other.with_suffix(f".{n:03d}"))
    twice = read_chart([cell, cell, other])
    assert len(twice.layer("DEPARE")) == len(once.layer("DEPARE")) == 364
    assert len(twice.cells) == 1
    assert any("given twice" in n for n in twice.notes)


def test_older_edition_is_dropped(tmp_path: Path) -> None:
    """The same cell name with fewer updates applied: the one with all four wins, the other is noted."""
    cell = shared_cell("US5WA22M.000")
    old = _link(cell, tmp_path / "old" / "US5WA22M.000")
    _link(cell.with_suffix(".001"), old.with_suffix(".001"))
    chart = read_chart([old, cell])
    assert [c.update for c in chart.cells] == ["4"]
    note = next(n for n in chart.notes if "given twice" in n)
    assert "update 4" in note and "update 1" in note and str(old) in note


def test_update_gap_is_an_error_naming_the_missing_file(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    cell = shared_cell("US5WA22M.000")
    gap = _link(cell, tmp_path / "US5WA22M.000")
    for n in (1, 3, 4):
        _link(cell.with_suffix(f".{n:03d}"), gap.with_suffix(f".{n:03d}"))
    with pytest.raises(ChartReadError, match=r"US5WA22M\.002.*\.003, \.004 would not be applied"):
        read_chart(gap)
    chart = read_chart(gap, allow_update_gap=True)
    assert chart.cells[0].update == "1"
    assert any("up to .001" in n for n in chart.notes)
    code = main(["chart", "info", str(gap)])
    err = capsys.readouterr().err
    assert code == 1 and "US5WA22M.002" in err and err.count("\n") == 1
    assert main(["chart", "info", str(gap), "--allow-update-gap"]) == 0


def test_folder_scan_reads_cells_not_json(tmp_path: Path) -> None:
    cell = shared_cell("GB5X01SW.000")
    _link(cell, tmp_path / "ENC" / "GB5X01SW.000")
    (tmp_path / "ENC" / "sub").mkdir()
    (tmp_path / "ENC" / "sub" / "notes.json").write_text('{"not": "a chart"}')
    assert [p.name for p in find_cells([tmp_path / "ENC"])[0]] == ["GB5X01SW.000"]
    (tmp_path / "empty").mkdir()
    with pytest.raises(ChartReadError, match="holds no .000 cell"):
        find_cells([tmp_path / "empty"])[0]


def test_old_cells_are_noted() -> None:
    chart = read_chart(shared_cell("US5WA22M.000"), today=dt.date(2026, 12, 14))
    assert any("US5WA22M.000" in n and "2020-06-26" in n and "6.5 years ago" in n for n in chart.notes)
    fresh = read_chart(shared_cell("US4MD81M.000"), today=dt.date(2026, 12, 14))
    assert not any("years ago" in n for n in fresh.notes)  # issued 2025-09-23: 1.2 years
    assert age_notes(chart.cells, dt.date(2021, 1, 1)) == []


def test_chart_info_json_lists_the_exchange_set(capsys) -> None:  # type: ignore[no-untyped-def]
    import json

    root = shared_cell("S64_2_1_1/ENC_ROOT")
    assert main(["chart", "info", str(root), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    cells = data["cells"]
    assert len(cells) == 6
    assert {c["band"] for c in cells} == {4, 5}
    for c in cells:
        assert set(c) >= {"name", "band", "scale", "edition", "update", "issue_date", "coverage_km2", "source"}
        assert c["scale"] > 0 and c["coverage_km2"] > 0 and len(c["issue_date"]) == 8


def test_generated_chart_dsid_layer_with_numbers(tmp_path: Path) -> None:
    import numpy as np
    import pyogrio.raw
    import shapely

    sea = shapely.box(0.0, 0.0, 0.1, 0.1)
    path = tmp_path / "gen.gpkg"
    for name, attrs in (("M_COVR", {"CATCOV": 1.0}), ("DEPARE", {"DRVAL1": 10.0})):
        pyogrio.raw.write(str(path), shapely.to_wkb(np.array([sea], dtype=object)), [np.array([v]) for v in attrs.values()],
                          list(attrs), layer=name, driver="GPKG", geometry_type="Unknown", crs="EPSG:4326",
                          append=path.exists())
    dsid = {"DSID_DSNM": np.array(["XX5GEN00.000"]), "DSID_INTU": np.array([5.0]), "DSPM_CSCL": np.array([20000.0]),
            "DSID_ISDT": np.array([20200101.0]), "DSID_EDTN": np.array([2.0])}
    pyogrio.raw.write(str(path), None, list(dsid.values()), list(dsid), layer="DSID", driver="GPKG", append=True)
    chart = read_chart(path, today=dt.date(2026, 12, 14))
    info = chart.cells[0]
    assert (info.name, info.band, info.scale, info.issue_date, info.edition) == ("XX5GEN00.000", 5, 20000, "20200101", "2")
    assert any("XX5GEN00.000" in n and "years ago" in n for n in chart.notes)


@pytest.mark.parametrize("where", [0, 30, 200])
def test_damaged_catalogue_is_one_line_error(tmp_path: Path, where: int, capsys) -> None:  # type: ignore[no-untyped-def]
    data = bytearray(shared_cell("S64_2_1_1/ENC_ROOT/CATALOG.031").read_bytes())
    data[where : where + 4] = b"XYZ!"
    (tmp_path / "CATALOG.031").write_bytes(bytes(data))
    code = main(["chart", "info", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 1 and "CATALOG.031" in err and err.count("\n") == 1 and "Traceback" not in err


def test_a_folder_with_an_exchange_set_and_loose_cells_loses_none(capsys) -> None:  # type: ignore[no-untyped-def]
    """
    Issue 31: ../shared/charts holds an S-64 exchange set (CATALOG.031) and loose NOAA cells beside it; only the
    catalogued cells used to be read, so a route off Tacoma was "outside the chart area" with US5WA22M.000 right
    there. Every cell is read; the one cell given twice (GB5X01SW, loose and in the set) once, with a note.
    """
    import json

    from tests.conftest import SHARED_CHARTS
    from usvmission.cli.main import main

    shared_cell("US5WA22M.000")
    cells, _ = find_cells([SHARED_CHARTS])
    names = sorted(p.name for p in cells)
    loose = sorted(p.name for p in SHARED_CHARTS.glob("*.000"))
    assert set(loose) <= set(names)  # every loose cell
    assert {"GB5X01NE.000", "GB4X0000.000"} <= set(names)  # and the exchange set's
    assert main(["chart", "info", str(SHARED_CHARTS), "--json", "--no-cache"]) == 0
    out, err = capsys.readouterr()
    listed = [c["name"] for c in json.loads(out)["cells"]]
    assert len(listed) == len(set(listed)) and set(loose) <= set(listed)
    assert err.count("GB5X01SW.000 given twice") == 1
