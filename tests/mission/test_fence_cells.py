"""
Fences round routes among real islands (issue 30), judged from the chart's own features (LNDARE, DEPARE/DRGARE,
OBSTRN/WRECKS/UWTROC), not from our navigable-water model: the area each fence allows holds no charted land, the
fence fits Rover's storage and holds every leg.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely

from tests.conftest import shared_cell

#: Six task points in water among islands on each cell (start, goal, four tasks), and the planning box.
CASES = {
    "US5AK3MM.000": ((-132.50, 56.05, -132.44, 56.09),
                     [(56.05825, -132.48116), (56.06189, -132.4699), (56.06391, -132.47532), (56.07038, -132.46364),
                      (56.07887, -132.46406), (56.07685, -132.46948)]),
    "US4MD81M.000": ((-76.50, 38.95, -76.40, 39.02),
                     [(38.95494, -76.40664), (38.96022, -76.45729), (38.96386, -76.40304), (38.97156, -76.41053),
                      (38.96994, -76.42612), (38.98534, -76.40392)]),
    "GB5X01SW.000": ((60.8867, -32.5533, 60.9467, -32.5133),  # the S-64 test cell, 32.5 S 60.9 E
                     [(-32.54627, 60.92967), (-32.53816, 60.93354), (-32.53329, 60.91916), (-32.52477, 60.91169),
                      (-32.51543, 60.92911), (-32.51746, 60.91114)]),
    "US5WA22M.000": ((-122.53, 47.27, -122.42, 47.33),
                     [(47.28261, -122.44826), (47.29314, -122.47436), (47.29962, -122.47779), (47.31135, -122.4589),
                      (47.30973, -122.49944), (47.31945, -122.47264)]),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_the_fence_lets_in_no_charted_land(name: str, tmp_path: Path) -> None:
    from usvmission.charts.reader import read_chart
    from usvmission.mission.export import mission_from_plan
    from usvmission.mission.fence import allowed_area, fence_allowed_unsafe, fence_frame
    from usvmission.mission.fencestore import FenceStorage
    from usvmission.mission.items import MissionParams
    from usvmission.planner import plan
    from usvmission.spec import load_spec

    box, pts = CASES[name]
    cell = shared_cell(name)
    text = (f'name = "f"\ncharts = ["{cell}"]\n[vessel]\ndraft_m = 2.0\nhazard_clearance_m = 20\n'
            f'[grid]\nhex_side = "30 m"\nbbox = {list(box)}\n'
            f"[start]\nlat = {pts[0][0]}\nlon = {pts[0][1]}\n[goal]\nlat = {pts[1][0]}\nlon = {pts[1][1]}\n")
    text += "".join(f'[[task]]\nname = "t{k}"\nlat = {a}\nlon = {b}\n' for k, (a, b) in enumerate(pts[2:]))
    spec = tmp_path / "f.toml"
    spec.write_text(text)
    result = plan(load_spec(spec))
    mission, fences = mission_from_plan(result, MissionParams())
    assert fences is not None and FenceStorage().fits(mission.fence)
    route = np.array([[mission.home_lon_deg, mission.home_lat_deg]] +
                     [[it.lon_deg, it.lat_deg] for it in mission.waypoints()])
    frame = fence_frame(result.model, route)
    # straight from the cell's LNDARE polygons, read again
    land = shapely.union_all([frame.geometry_to_xy(g) for g in read_chart(cell).layer("LNDARE").of_dimension(2).geometries])
    allowed = allowed_area(fences, frame)
    assert float(shapely.area(shapely.intersection(allowed, land))) < 1.0
    x, y = frame.to_xy(route[:, 0], route[:, 1])
    assert shapely.covers(allowed, shapely.buffer(shapely.LineString(np.column_stack([x, y])), 4.9))
    vessel = result.spec.vessel
    by_class, _ = fence_allowed_unsafe(result.model.chart, fences, frame, route, vessel.required_depth_m,
                                       vessel.hazard_clearance_m)
    assert "LNDARE" not in by_class
    assert by_class.get("DEPARE", 0.0) + by_class.get("DRGARE", 0.0) < 0.01 * float(shapely.area(allowed))
