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


def _seam_legs(pair: tuple[str, ...], fine: str, coarse: str, legs: list[tuple[tuple[float, float], tuple[float, float]]],
               box: tuple[float, float, float, float]) -> tuple[int, int]:
    """
    Legs across a seam that each cell alone finds clean on its own side, and how many of those the quilt alarms.

    The part of a leg inside the detailed cell's coverage is checked against that cell alone, the rest against
    the coarse cell alone (leaving its coverage is the only alarm allowed there); where both are clean the
    quilt, in either order of the cells, must raise no alarm and its navigable water must hold the whole leg.
    """
    from usvmission.charts.navigable import navigable_area
    from usvmission.geo import metric_frame
    from usvmission.routing.check import check_route

    frame = metric_frame((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)
    alone = {name: navigable_area(_read(name), VESSEL, frame, box) for name in (fine, coarse)}
    inner = frame.geometry_to_xy(_read(fine).coverage())

    def clean_alone(name: str, part: shapely.Geometry) -> bool:
        lon, lat = frame.to_lonlat(*shapely.get_coordinates(part).T)
        report = check_route(_read(name), VESSEL, list(zip(lat, lon)), area=alone[name])
        return not [f for f in report.alarms if f.object_class != "M_COVR"]

    clean = alarmed = 0
    quilts = [navigable_area(_read(*order), VESSEL, frame, box) for order in (pair, pair[::-1])]
    for a, b in legs:
        line = shapely.LineString(np.column_stack(frame.to_xy([a[1], b[1]], [a[0], b[0]])))
        inside, outside = shapely.intersection(line, inner), shapely.difference(line, inner)
        assert shapely.length(inside) > 100 and shapely.length(outside) > 100  # it really crosses
        if not (clean_alone(fine, inside) and clean_alone(coarse, outside)):
            continue
        clean += 1
        for order, quilted in zip((pair, pair[::-1]), quilts):
            report = check_route(_read(*order), VESSEL, [a, b], area=quilted)
            alarmed += bool(report.alarms) or not shapely.covers(quilted.water, line)
    return clean, alarmed


def test_legs_across_the_annapolis_seam_see_deep_water_in_both_orders() -> None:
    coarse, fine = str(shared_cell("US4MD81M.000")), str(shared_cell("US5MD1MC.000"))
    south = [((38.9215, lon), (38.9285, lon)) for lon in np.arange(-76.4975, -76.4300, 0.0025)]  # the southern edge
    east = [((lat, -76.4290), (lat, -76.4210)) for lat in np.arange(38.930, 38.998, 0.004)]  # the eastern edge
    clean, alarmed = _seam_legs((coarse, fine), fine, coarse, south + east, (-76.51, 38.91, -76.41, 39.01))
    assert clean >= 10 and alarmed == 0


def test_legs_across_the_exchange_set_seam_see_deep_water_in_both_orders() -> None:
    shared_cell("S64_2_1_1/ENC_ROOT/CATALOG.031")
    coarse, fine = str(EXCHANGE / "GB4X0000.000"), str(EXCHANGE / "GB5X01SW.000")
    south = [((-32.5560, lon), (-32.5490, lon)) for lon in np.arange(60.880, 60.965, 0.003)]
    east = [((lat, 60.9630), (lat, 60.9710)) for lat in np.arange(-32.549, -32.502, 0.003)]
    clean, alarmed = _seam_legs((coarse, fine), fine, coarse, south + east, (60.86, -32.57, 60.98, -32.49))
    assert clean >= 5 and alarmed == 0
