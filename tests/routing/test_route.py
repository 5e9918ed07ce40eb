"""Route metrics: potential hazards counted over the path's cells equal the whole-grid count."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.maps import random_env
from usvmission.grid.hexgrid import EVEN_ROW_NEIGHBOURS, ODD_ROW_NEIGHBOURS
from usvmission.grid.raster import segment_cells
from usvmission.routing.route import potential_hazards


def whole_grid_count(env, xy) -> int:  # type: ignore[no-untyped-def]
    """The reference: mark touched cells and neighbours on a padded copy of the grid, count unnavigable ones."""
    nrows, ncols = env.grid.shape
    near = np.zeros((nrows + 2, ncols + 2), dtype=bool)
    for p, q in zip(xy[:-1], xy[1:]):
        rows, cols = segment_cells(env.grid, p[0], p[1], q[0], q[1])
        keep = (rows >= -1) & (rows <= nrows) & (cols >= -1) & (cols <= ncols)
        rows, cols = rows[keep], cols[keep]
        near[rows + 1, cols + 1] = True
        for parity in (0, 1):
            sel = (rows & 1) == parity
            for dr, dc in ODD_ROW_NEIGHBOURS if parity else EVEN_ROW_NEIGHBOURS:
                near[np.clip(rows[sel] + dr + 1, 0, nrows + 1), np.clip(cols[sel] + dc + 1, 0, ncols + 1)] = True
    blocked = np.ones((nrows + 2, ncols + 2), dtype=bool)
    blocked[1:-1, 1:-1] = ~env.navigable
    return int((near & blocked).sum())


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.lists(st.tuples(st.floats(-0.05, 1.05), st.floats(-0.05, 1.05)), min_size=2, max_size=6))
def test_potential_hazards_match_the_whole_grid_count(seed: int, pts: list[tuple[float, float]]) -> None:
    _, env = random_env(seed)
    x0, y0, x1, y1 = env.grid.bounds()
    xy = np.array([(x0 + u * (x1 - x0), y0 + v * (y1 - y0)) for u, v in pts])
    assert potential_hazards(env, xy) == whole_grid_count(env, xy)


def _walled_sea(area_class: str, attributes: dict[str, float] | None = None):  # type: ignore[no-untyped-def]
    """
    A made-up chart near (0, 0): deep water 3.3 x 2.2 km, a wall of land with one gap 67 m wide (so 100 m cells
    block it and the exact corridor is taken), and past the gap an area of ``area_class`` across the direct way.
    """
    import shapely

    from usvmission.charts.chart import Chart

    sea = shapely.box(0.0, 0.0, 0.03, 0.02)
    wall = shapely.difference(shapely.box(0.010, 0.0, 0.011, 0.02), shapely.box(0.0099, 0.0097, 0.0111, 0.0103))
    area = shapely.box(0.015, 0.007, 0.020, 0.013)
    return Chart.from_geometries({"M_COVR": [(sea, {"CATCOV": 1})], "DEPARE": [(sea, {"DRVAL1": 10.0})],
                                  "LNDARE": [(wall, {})], area_class: [(area, attributes or {})]}), area  # type: ignore[arg-type]


@pytest.mark.parametrize(("area_class", "policy", "round_it"), [
    ("MIPARE", {"military": "avoid"}, True),  # x10: 5 km more cost through it, 0.2 km more round it
    ("CTNARE", {"caution": "caution"}, True),  # x2: 0.56 km more through it
    ("CTNARE", {"caution": "caution", "caution_factor": 1.2}, False),  # x1.2: 0.11 km through beats 0.2 round
])
def test_the_corridor_weighs_areas_as_the_grid_does(area_class: str, policy: dict[str, object], round_it: bool) -> None:
    import shapely

    from usvmission.charts.rules import AreaPolicy
    from usvmission.grid.model import build_model
    from usvmission.routing.route import plan_route
    from usvmission.units import HexSide
    from usvmission.vessel import VesselProfile

    chart, area = _walled_sea(area_class)
    vessel = VesselProfile(draft_m=2.0, hazard_clearance_m=20.0)
    start, goal = (0.010, 0.005), (0.010, 0.025)  # (lat, lon) either side of the wall and the area
    lengths = {}
    kind = next(k for k in policy if not k.endswith("_factor"))
    for action in ("allow", "weighed"):
        rules = AreaPolicy.from_mapping({kind: "allow"} if action == "allow" else policy)
        model = build_model(chart, vessel, HexSide(100.0, "m"), (0.0, 0.0, 0.03, 0.02), policy=rules)
        route = plan_route(model, start, goal)
        assert route.corridor  # the gap is narrower than the cells allow
        x, y = model.frame.to_xy(np.array([0.015, 0.020]), np.array([0.007, 0.013]))
        interior = shapely.box(x[0] + 0.5, y[0] + 0.5, x[1] - 0.5, y[1] - 0.5)  # the way round may run along its edge
        inside = shapely.length(shapely.intersection(shapely.LineString(route.xy), interior))
        lengths[action] = (float(shapely.length(shapely.LineString(route.xy))), float(inside))
    assert lengths["allow"][1] > 500.0  # the shortest way crosses the area
    if round_it:
        assert lengths["weighed"][1] < 1.0  # weighed, the corridor goes round it
        assert lengths["weighed"][0] > lengths["allow"][0] + 100.0
    else:
        assert lengths["weighed"] == pytest.approx(lengths["allow"])


def test_the_corridor_keeps_out_of_a_traffic_lane_it_would_run_against() -> None:
    import shapely

    from usvmission.grid.model import build_model
    from usvmission.routing.check import check_route
    from usvmission.routing.route import plan_route
    from usvmission.units import HexSide
    from usvmission.vessel import VesselProfile

    vessel = VesselProfile(draft_m=2.0, hazard_clearance_m=20.0)
    start, goal = (0.010, 0.005), (0.010, 0.025)
    found = {}
    for orient in (90.0, 270.0):  # eastbound traffic (the boat's way) or westbound (against it)
        chart, _ = _walled_sea("TSSLPT", {"ORIENT": orient})
        model = build_model(chart, vessel, HexSide(100.0, "m"), (0.0, 0.0, 0.03, 0.02))
        route = plan_route(model, start, goal)
        assert route.corridor
        report = check_route(chart, vessel, route.waypoints_latlon, area=model.area)
        found[orient] = ([f.rule for f in report.alarms], float(shapely.length(shapely.LineString(route.xy))))
    assert found[90.0][0] == [] and found[270.0][0] == []  # with the lane, and kept out of it against it
    assert found[270.0][1] > found[90.0][1] + 100.0  # the way round is longer
