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
