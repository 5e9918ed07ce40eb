"""The navigable area keeps the clearance exactly: its polygon's chords never come nearer than asked."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from tests.conftest import shared_cell
from usvmission.charts.navigable import clear_buffer, navigable_area
from usvmission.charts.reader import read_chart
from usvmission.geo import metric_frame
from usvmission.vessel import VesselProfile


@pytest.mark.parametrize(("cell", "box"), [
    ("US5WA22M.000", (-122.45, 47.25, -122.40, 47.29)),   # Commencement Bay's waterways: piers and pontoons
    ("US5AK3MM.000", (-132.4876, 56.0547, -132.4517, 56.0814)),   # Burnett Inlet: rocks and islets
])
def test_water_keeps_the_clearance_from_every_unsafe_boundary(cell: str, box: tuple[float, float, float, float]) -> None:
    vessel = VesselProfile(draft_m=2.0, under_keel_m=0.5, hazard_clearance_m=20.0, buoy_clearance_m=8.0)
    chart = read_chart(shared_cell(cell))
    frame = metric_frame((box[0] + box[2]) / 2, (box[1] + box[3]) / 2)
    area = navigable_area(chart, vessel, frame, box)
    edge = shapely.segmentize(shapely.boundary(area.water), 0.25)  # the chords' midpoints too
    probes = shapely.points(shapely.get_coordinates(edge))
    assert len(probes) > 1000
    shallow = shapely.difference(shapely.difference(area.coverage, area.deep), area.land)
    for geom in (area.land, shallow):
        assert shapely.distance(geom, probes).min() >= vessel.hazard_clearance_m - 1e-6
    dangers = [f.geometry for f in area.features if f.rule != "floating mark"]
    marks = [f.geometry for f in area.features if f.rule == "floating mark"]
    assert dangers
    tree = shapely.STRtree(probes)
    for geoms, keep in ((dangers, vessel.hazard_clearance_m), (marks, vessel.buoy_clearance_m)):
        for g in geoms:
            near = tree.query(g, predicate="dwithin", distance=keep + 1.0)
            if near.size:
                assert shapely.distance(g, probes[near]).min() >= keep - 1e-6


def test_clear_buffer_chords_lie_outside_the_circle() -> None:
    ring = shapely.boundary(clear_buffer(shapely.Point(0.0, 0.0), 10.0))
    mids = shapely.get_coordinates(shapely.segmentize(ring, 0.01))
    assert np.hypot(mids[:, 0], mids[:, 1]).min() >= 10.0 - 1e-9
    plain = shapely.get_coordinates(shapely.segmentize(shapely.boundary(shapely.buffer(shapely.Point(0, 0), 10.0)), 0.01))
    assert np.hypot(plain[:, 0], plain[:, 1]).min() < 9.99  # what GEOS alone gives: chords inside the circle
