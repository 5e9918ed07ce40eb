"""The cost network with traffic lanes: a pair is searched back only where a lane could change the way back."""

from __future__ import annotations

import numpy as np

from tests.conftest import shared_cell
from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_model
from usvmission.routing.network import Point, build_network
from usvmission.routing.search import astar, lanes_matter
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile


def test_directed_costs_equal_every_ordered_search() -> None:
    chart = read_chart(shared_cell("US5WA22M.000"))
    model = build_model(chart, VesselProfile(draft_m=2.0, hazard_clearance_m=20.0), parse_hex_side("40 m"))
    env = model.env
    assert env.directional
    # points round the lane (47.32, -122.44 .. -122.475) and far from it
    latlon = [(47.3205, -122.4418), (47.3000, -122.4750), (47.3150, -122.5200), (47.2700, -122.4400),
              (47.2900, -122.4900), (47.3100, -122.4600)]
    pts = []
    for k, (lat, lon) in enumerate(latlon):
        r, c = model.cell_of_lonlat(lon, lat)
        if env.navigable[r, c]:
            pts.append(Point(f"p{k}", lat, lon))
    assert len(pts) >= 5
    net = build_network(model, pts, strategy="pairwise")
    cells = [model.check_point(p.name, p.lat_deg, p.lon_deg) for p in pts]
    skipped = 0
    for i in range(len(pts)):
        for j in range(len(pts)):
            if i == j:
                continue
            want = astar(env, cells[i], cells[j]).cost
            assert net.sailing_cost[i, j] == np.float64(want) or abs(net.sailing_cost[i, j] - want) < 1e-6 * want
            if i < j and not lanes_matter(env, astar(env, cells[i], cells[j])):
                skipped += 1
    assert skipped > 0  # some ways back were taken as the reversed path, and still equal the search


def test_network_threads_build_each_shared_field_once(monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """
    Issue 30: task points deep inside an entry-restricted area (US4MD81M's Naval Research Laboratory areas, x10),
    so every search asks for the penalty-depth field, searched by 8 workers at once on a fresh model 50 times.
    Two workers used to fill that field together (8 kernels at once in one array, 19 fills for 2 levels): the
    process died with SIGSEGV when the nogil kernel's queue overran, or searched on a half-built bound. Now each
    level is filled once, by one thread, and every run gives the one-worker answer.
    """
    import threading
    from dataclasses import replace

    import usvmission.grid.raster as raster
    from usvmission.grid.model import build_for_points

    chart = read_chart(shared_cell("US4MD81M.000"))
    vessel = VesselProfile(draft_m=2.0, hazard_clearance_m=20.0)
    latlon = [(38.640, -76.470), (38.690, -76.455), (38.655, -76.462), (38.675, -76.470), (38.665, -76.452),
              (38.685, -76.465)]
    model, _ = build_for_points(chart, vessel, parse_hex_side("10 m"), latlon, lambda m: None,
                                (-76.48, 38.63, -76.45, 38.70))
    pts = [Point(f"p{k}", lat, lon) for k, (lat, lon) in enumerate(latlon)]
    cells = [model.check_point(p.name, p.lat_deg, p.lon_deg) for p in pts]
    assert all(model.env.penalty is not None and model.env.penalty[c] == 2 for c in cells)  # all inside, avoided
    want = build_network(replace(model, env=replace(model.env)), pts, strategy="pairwise", workers=1)
    levels = len(model.env.penalty_levels)
    assert levels >= 1

    real = raster.hex_depth_kernel
    guard = threading.Lock()
    fills: dict[int, int] = {}  # id of the output array -> times filled
    inside = [0, 0]  # kernels running now, most at once

    def counted(inside_cells, passable, offs, out):  # type: ignore[no-untyped-def]
        with guard:
            fills[out.ctypes.data] = fills.get(out.ctypes.data, 0) + 1
            inside[0] += 1
            inside[1] = max(inside[1], inside[0])
        try:
            real(inside_cells, passable, offs, out)
        finally:
            with guard:
                inside[0] -= 1

    monkeypatch.setattr(raster, "hex_depth_kernel", counted)
    for _ in range(50):
        fresh = replace(model, env=replace(model.env))  # a new environment: no field built yet
        fills.clear()
        got = build_network(fresh, pts, strategy="pairwise", workers=8)
        np.testing.assert_array_equal(got.sailing_cost, want.sailing_cost)
        assert sorted(fills.values()) == [1] * levels  # each level's field filled exactly once
    assert inside[1] == 1  # never two kernels at once
