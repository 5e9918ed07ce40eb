"""Reading real S-57 cells and OGR sources; bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely

from tests.conftest import REAL_CELLS, shared_cell
from usvmission.charts.reader import read_chart
from usvmission.errors import ChartContentError, ChartReadError

# feature counts from ../shared/charts/README.md (GDAL 3.12, updates applied)
EXPECTED = {
    "US5AK3MM.000": {"LNDARE": 32, "DEPARE": 69, "COALNE": 33, "OBSTRN": 3, "UWTROC": 43},
    "US5OH10M.000": {"LNDARE": 66, "DEPARE": 197, "COALNE": 174, "OBSTRN": 58, "WRECKS": 7, "UWTROC": 76, "DRGARE": 2},
    "US4MD81M.000": {"LNDARE": 183, "DEPARE": 525, "COALNE": 1826, "OBSTRN": 219, "WRECKS": 111, "UWTROC": 18, "DRGARE": 7},
    "US5WA22M.000": {"LNDARE": 67, "DEPARE": 364, "COALNE": 123, "OBSTRN": 123, "WRECKS": 20, "UWTROC": 9, "DRGARE": 21},
    "GB5X01SW.000": {"LNDARE": 19, "DEPARE": 188, "COALNE": 15, "OBSTRN": 26, "WRECKS": 2, "UWTROC": 12, "DRGARE": 9},
}
UPDATES = {"US4MD81M.000": "3", "US5WA22M.000": "4"}


@pytest.mark.shared
@pytest.mark.parametrize("name", REAL_CELLS)
def test_real_cell_counts(name: str) -> None:
    """Counts per object class equal the README's GDAL counts; updates are applied."""
    chart = read_chart(shared_cell(name))
    counts = chart.counts()
    for cls, n in EXPECTED[name].items():
        assert counts[cls] == n, cls
    assert chart.cells[0].update == UPDATES.get(name, "0")
    assert chart.cells[0].driver == "S57"


@pytest.mark.shared
def test_depare_lines_are_kept_apart() -> None:
    """GB5X01SW has 94 LineString DEPARE: they are not areas."""
    chart = read_chart(shared_cell("GB5X01SW.000"))
    dims = shapely.get_dimensions(chart.layer("DEPARE").geometries)
    assert int((dims == 1).sum()) == 94 and len(chart.layer("DEPARE").of_dimension(2)) == 94


@pytest.mark.shared
def test_null_drval1_is_nan() -> None:
    """US5OH10M has 7 DEPARE polygons without DRVAL1."""
    chart = read_chart(shared_cell("US5OH10M.000"))
    assert int(np.isnan(chart.layer("DEPARE").of_dimension(2).attribute("DRVAL1")).sum()) == 7


def test_demo_chart_and_folder(demo_chart) -> None:  # type: ignore[no-untyped-def]
    """The demo GeoPackage is read through the same path, from its folder."""
    assert demo_chart.counts()["LNDARE"] >= 5
    assert demo_chart.cells[0].driver == "GPKG"


@pytest.mark.parametrize(
    "content, message",
    [(b"", "not recognized"), (b"hello world", "not recognized"), (None, "no such file")],
)
def test_bad_sources(tmp_path: Path, content: bytes | None, message: str) -> None:
    """Missing and garbage files raise ChartReadError naming the problem."""
    path = tmp_path / "X.000"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(ChartReadError, match=message):
        read_chart(path)


@pytest.mark.shared
def test_truncated_cell(tmp_path: Path) -> None:
    """A truncated .000 raises ChartReadError."""
    src = shared_cell("US5AK3MM.000").read_bytes()
    path = tmp_path / "T.000"
    path.write_bytes(src[: len(src) // 2])
    with pytest.raises(ChartReadError):
        read_chart(path)


def test_source_without_chart_classes(tmp_path: Path) -> None:
    """An OGR source with none of the object classes raises ChartContentError."""
    path = tmp_path / "x.geojson"
    path.write_text('{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"Point","coordinates":[1,2]}}]}')
    with pytest.raises(ChartContentError):
        read_chart(path)


def test_demo_generator_is_deterministic(tmp_path: Path, demo_chart) -> None:  # type: ignore[no-untyped-def]
    """charts/make_demo.py regenerates the committed demo chart feature for feature."""
    import importlib.util

    from tests.conftest import ROOT

    spec = importlib.util.spec_from_file_location("make_demo", ROOT / "charts" / "make_demo.py")
    assert spec and spec.loader
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "d.gpkg"
    mod.write(out)
    fresh = read_chart(out)
    assert fresh.counts() == demo_chart.counts()
    for name in fresh.counts():
        a, b = fresh.layer(name).geometries, demo_chart.layer(name).geometries
        assert all(shapely.equals_exact(x, y, 1e-12) for x, y in zip(a, b))


def test_gdal_warnings_from_the_reading_threads_become_notes_not_raw_lines(tmp_path: Path) -> None:
    """GDAL's default handler on a worker thread printed "Warning 1: ..." straight to the terminal (issue 24)."""
    import json
    import subprocess
    import sys

    chart = tmp_path / "LNDARE.geojson"
    chart.write_text(json.dumps({"type": "FeatureCollection", "name": "LNDARE", "features": [
        {"type": "Feature", "properties": {},
         "geometry": {"type": "Polygon", "coordinates": [[[0, 0], [0.01, 0], [0.01, 0.01], [0, 0.01], [0, 0]]]}},
        {"type": "Feature", "properties": {},  # five coordinates: GDAL warns and ignores the extra ones
         "geometry": {"type": "Point", "coordinates": [0.005, 0.005, 1, 1, 1]}}]}))
    run = subprocess.run([sys.executable, "-m", "usvmission", "chart", "info", str(chart), "--no-cache"],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr
    assert "Warning 1" not in run.stderr
    assert "warning: GDAL, reading LNDARE.geojson: OGRGeoJSONReadRawPoint(): too many members" in run.stderr
