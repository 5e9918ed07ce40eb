"""`usvmission chart info` and `usvmission grid` on every real cell and the demo chart."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import DEMO_CHART, REAL_CELLS, shared_cell
from usvmission.cli.main import main


def run(capsys, *args: str) -> tuple[int, str, str]:  # type: ignore[no-untyped-def]
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.shared
@pytest.mark.parametrize("name", REAL_CELLS)
def test_chart_info_and_grid_on_real_cells(capsys, tmp_path: Path, name: str) -> None:  # type: ignore[no-untyped-def]
    """Both commands succeed on each real cell and report consistent numbers."""
    path = str(shared_cell(name))
    code, out, _ = run(capsys, "chart", "info", path, "--json")
    assert code == 0
    info = json.loads(out)
    assert info["layers"]["DEPARE"] > 0 and len(info["bbox"]) == 4
    png = tmp_path / "g.png"
    code, out, _ = run(capsys, "grid", path, "--hex-side", "60 m", "-o", str(png), "--json")
    assert code == 0, out
    summary = json.loads(out)
    assert 0 < summary["navigable"] < summary["cells"] and png.stat().st_size > 10_000


def test_grid_geojson_on_demo(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """GeoJSON has one polygon per cell with cube coordinates summing to zero."""
    out_path = tmp_path / "g.geojson"
    code, out, _ = run(capsys, "grid", str(DEMO_CHART), "--hex-side", "0.004 deg", "-o", str(out_path), "--json")
    assert code == 0
    summary = json.loads(out)
    data = json.loads(out_path.read_text())
    assert len(data["features"]) == summary["cells"]
    props = [f["properties"] for f in data["features"]]
    assert all(p["x"] + p["y"] + p["z"] == 0 for p in props)
    assert sum(p["navigable"] for p in props) == summary["navigable"]
    assert all((p["weight"] is None) != p["navigable"] for p in props)


@pytest.mark.parametrize(
    "args, needle",
    [
        (["chart", "info", "/no/such.000"], "no such file"),
        (["grid", str(DEMO_CHART), "--hex-side", "0 m"], "positive"),
        (["grid", str(DEMO_CHART), "--hex-side", "-3 m"], "must be a positive length, got -3"),
        (["grid", str(DEMO_CHART), "--hex-side", "0 m"], "must be a positive length, got 0"),
        (["grid", str(DEMO_CHART), "--hex-side", "15"], 'has no unit: write "15 m" (metres) or "15 deg"'),
        (["grid", str(DEMO_CHART), "--hex-side", "0.05 m"], "limit"),
        (["grid", str(DEMO_CHART), "--bbox", "10,10,11,11"], "outside the chart"),
        (["grid", str(DEMO_CHART), "--bbox", "nan,21.6,112.6,21.7"], "bbox"),
    ],
)
def test_bad_input_is_one_line(capsys, args: list[str], needle: str) -> None:  # type: ignore[no-untyped-def]
    """Bad input: exit 1, one line on stderr naming the cause, no traceback."""
    code, _, err = run(capsys, *args)
    assert code == 1
    assert needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_output_name_writes_nothing(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """A bad second -o is refused before the first output is written."""
    png = tmp_path / "g.png"
    code = main(["grid", str(DEMO_CHART), "--hex-side", "0.01 deg", "-o", str(png), "-o", str(tmp_path / "g.txt")])
    assert code == 1 and not png.exists() and "use a .png, .geojson or .gpkg" in capsys.readouterr().err


def test_written_files_have_normal_permissions(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """Atomic writes do not leave mkstemp's 0600 mode."""
    import os
    import stat

    png = tmp_path / "g.png"
    assert main(["grid", str(DEMO_CHART), "--hex-side", "0.01 deg", "-o", str(png)]) == 0
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(png.stat().st_mode) == 0o666 & ~mask
