"""Many cells: the most detailed cell governs, whatever the order; real overlaps and a synthetic shoal."""

from __future__ import annotations

import functools
import itertools
import math
from pathlib import Path

import numpy as np
import pyogrio.raw
import pytest
import shapely

from tests.conftest import SHARED_CHARTS, shared_cell
from usvmission.charts.reader import read_chart
from usvmission.errors import NoPathError
from usvmission.grid.model import build_model
from usvmission.routing.route import plan_route
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile

VESSEL = VesselProfile(draft_m=2.0, under_keel_m=0.5, hazard_clearance_m=20.0)
SIDE = parse_hex_side("25 m")
EXCHANGE = SHARED_CHARTS / "S64_2_1_1" / "ENC_ROOT"


@functools.lru_cache(maxsize=8)
def _read(*paths: str):  # type: ignore[no-untyped-def]
    return read_chart([Path(p) for p in paths])


def _compare(pair: tuple[str, ...], alone: str, detailed: str, box: tuple[float, float, float, float]) -> int:
    """Cells of the quilted model, away from the detailed cell's seam, that differ from ``alone``'s model."""
    quilted = build_model(_read(*pair), VESSEL, SIDE, box)
    single = build_model(_read(alone), VESSEL, SIDE, box)
    assert quilted.grid.shape == single.grid.shape
    g = quilted.grid
    rr, cc = np.indices(g.shape)
    x, y = g.centre(rr.ravel(), cc.ravel())
    seam = quilted.frame.geometry_to_xy(shapely.boundary(_read(detailed).coverage()))
    far = (shapely.distance(seam, shapely.points(x, y)) > VESSEL.hazard_clearance_m + 3 * SIDE.value).reshape(g.shape)
    assert far.sum() > 1000 and quilted.env.navigable[far].sum() > 500
    return int((quilted.env.navigable != single.env.navigable)[far].sum())


def test_us4md81m_over_us5md1mc() -> None:
    coarse, fine = str(shared_cell("US4MD81M.000")), str(shared_cell("US5MD1MC.000"))
    inside = (-76.49, 38.935, -76.435, 38.99)
    outside = (-76.40, 38.90, -76.33, 39.00)
    assert _compare((coarse, fine), fine, fine, inside) == 0
    assert _compare((coarse, fine), coarse, fine, outside) == 0
    # the two cells really disagree inside: the merged model of old would not have equalled either
    assert _compare((coarse, fine), coarse, fine, inside) > 100


def test_gb4x0000_over_gb5x01sw_from_the_exchange_set() -> None:
    shared_cell("S64_2_1_1/ENC_ROOT/CATALOG.031")
    coarse, fine = str(EXCHANGE / "GB4X0000.000"), str(EXCHANGE / "GB5X01SW.000")
    inside = (60.89, -32.545, 60.95, -32.51)
    assert _compare((str(EXCHANGE),), fine, fine, inside) == 0
    assert _compare((coarse, fine), fine, fine, inside) == 0
    outside = (61.05, -32.60, 61.25, -32.40)
    assert _compare((str(EXCHANGE),), coarse, fine, outside) == 0


def test_order_does_not_matter() -> None:
    cells = [str(shared_cell("US4MD81M.000")), str(shared_cell("US5MD1MC.000"))]
    box = (-76.53, 38.90, -76.40, 39.02)  # across the seam
    models = [build_model(read_chart(list(order)), VESSEL, SIDE, box) for order in itertools.permutations(cells)]
    assert models[0].grid.shape == models[1].grid.shape
    assert (models[0].env.navigable == models[1].env.navigable).all()
    assert [c.name for c in read_chart(cells).cells] == [c.name for c in read_chart(cells[::-1]).cells] == \
        ["US5MD1MC.000", "US4MD81M.000"]


def test_exchange_set_lists_six_cells_with_bands_and_scales() -> None:
    chart = read_chart(shared_cell("S64_2_1_1/ENC_ROOT"))
    assert len(chart.cells) == 6
    assert {c.band for c in chart.cells} == {4, 5}
    assert chart.cells[-1].name == "GB4X0000.000" and chart.cells[-1].scale == 52000
    assert all(c.scale > 0 and c.coverage_km2 > 0 for c in chart.cells)


def _write(path: Path, layers: dict[str, list[tuple[shapely.Geometry, dict[str, float]]]], dsid: dict[str, object]) -> Path:
    for name, feats in layers.items():
        keys = sorted({k for _, a in feats for k in a})
        pyogrio.raw.write(str(path), shapely.to_wkb(np.array([g for g, _ in feats], dtype=object)),
                          [np.array([a.get(k, math.nan) for _, a in feats]) for k in keys], keys, layer=name,
                          driver="GPKG", geometry_type="Unknown", crs="EPSG:4326", append=path.exists())
    if dsid:
        keys = sorted(dsid)
        pyogrio.raw.write(str(path), None, [np.array([dsid[k]]) for k in keys], keys, layer="DSID", driver="GPKG",
                          append=True)
    return path


def test_detailed_shoal_inside_a_coarse_deep_cell_is_routed_round(tmp_path: Path) -> None:
    sea = shapely.box(0.0, 0.0, 0.1, 0.1)
    inner = shapely.box(0.03, 0.03, 0.07, 0.07)
    shoal = shapely.Point(0.05, 0.05).buffer(0.006)
    coarse = _write(tmp_path / "coarse.gpkg", {"M_COVR": [(sea, {"CATCOV": 1})], "DEPARE": [(sea, {"DRVAL1": 20.0})]},
                    {"DSID_DSNM": "XX3COARS.000", "DSID_INTU": 3, "DSPM_CSCL": 180000, "DSID_EDTN": "1", "DSID_ISDT": "20260101"})
    fine = _write(tmp_path / "fine.gpkg", {"M_COVR": [(inner, {"CATCOV": 1})],
                                            "DEPARE": [(inner.difference(shoal), {"DRVAL1": 12.0}), (shoal, {"DRVAL1": 0.5})]},
                  {"DSID_DSNM": "XX5FINE0.000", "DSID_INTU": 5, "DSPM_CSCL": 20000, "DSID_EDTN": "1", "DSID_ISDT": "20260101"})
    a, b = (0.05, 0.02), (0.05, 0.08)  # (lat, lon) either side of the shoal
    for order in ([coarse, fine], [fine, coarse]):
        chart = read_chart(order)
        assert [c.band for c in chart.cells] == [5, 3]
        model = build_model(chart, VESSEL, parse_hex_side("20 m"))
        route = plan_route(model, a, b)
        line = shapely.LineString(route.lonlat)
        assert not shapely.intersects(line, shoal)
        assert route.length_m > 1.01 * 0.06 * 111_320  # round it, not over it
    merged = read_chart([coarse, fine], quilting=False)  # the old union of depth areas goes straight over it
    straight = plan_route(build_model(merged, VESSEL, parse_hex_side("20 m")), a, b)
    assert shapely.intersects(shapely.LineString(straight.lonlat), shoal)


def test_coverage_holes_are_unnavigable(tmp_path: Path) -> None:
    left, right = shapely.box(0.0, 0.0, 0.05, 0.1), shapely.box(0.06, 0.0, 0.11, 0.1)
    one = _write(tmp_path / "one.gpkg", {"M_COVR": [(left, {"CATCOV": 1})], "DEPARE": [(left, {"DRVAL1": 20.0})]},
                 {"DSID_DSNM": "XX5ONE00.000", "DSID_INTU": 5, "DSPM_CSCL": 20000})
    two = _write(tmp_path / "two.gpkg", {"M_COVR": [(right, {"CATCOV": 1})], "DEPARE": [(right, {"DRVAL1": 20.0})]},
                 {"DSID_DSNM": "XX5TWO00.000", "DSID_INTU": 5, "DSPM_CSCL": 20000})
    model = build_model(read_chart([one, two]), VESSEL, parse_hex_side("50 m"))
    with pytest.raises(NoPathError):
        plan_route(model, (0.05, 0.02), (0.05, 0.09))
