"""
What `check` judges against what ArduPilot Rover 4.6.2 (SITL motorboat) sails: a zigzag of 90, 135 and 160 degree
turns and a U-turn 30 m wide, flown at 2 m/s with WP_RADIUS 10 m. Every reported position must lie near the paths
the check judged (the polyline and the two sailed tracks at the vessel's turn radius).
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import pytest
import shapely

from tests.conftest import ardurover, sitl_instance

pytestmark = [pytest.mark.sitl, pytest.mark.ardupilot]

HOME = (21.83, 112.663)
ZIGZAG_XY = [(0, 0), (0, 250), (250, 250), (250 + 250 * math.cos(math.radians(-45)), 250 + 250 * math.sin(math.radians(-45))),
             (0, 400), (0, 150), (30, 150), (30, 420)]


def test_the_flown_zigzag_lies_on_the_paths_check_judged(capsys) -> None:  # type: ignore[no-untyped-def]
    ardurover()
    from usvmission.geo import metric_frame
    from usvmission.mission.routepoints import RoutePoint, mission_from_points
    from usvmission.routing.check import SAILED_OFF_M
    from usvmission.routing.sailed import SailParams, sailed_path
    from usvmission.sim import ardupilot
    from usvmission.vehicle.link import MavlinkLink
    from usvmission.vehicle.operations import StartCheck, monitor_mission, start_mission
    from usvmission.vehicle.transfer import upload_and_verify
    from usvmission.vessel import VesselProfile

    frame = metric_frame(HOME[1], HOME[0])
    xy = np.asarray(ZIGZAG_XY, dtype=float)
    lon, lat = frame.to_lonlat(xy[:, 0], xy[:, 1])
    mission = mission_from_points([RoutePoint(float(a), float(o)) for a, o in zip(lat, lon)], cruise_speed_mps=2.0)
    sim = ardupilot.start(*HOME, speedup=20, instance=sitl_instance(), workdir=Path(tempfile.mkdtemp()))
    try:
        with MavlinkLink(sim.url) as link:
            link.connect(timeout_s=30)
            link.wait_ready(60)
            for name, value in (("WP_RADIUS", 10.0), ("WP_SPEED", 2.0), ("CRUISE_SPEED", 2.0)):
                link.set_param(name, value)
            assert upload_and_verify(link.port(), mission, fence=False, rally=False, readiness=link).verified
            start_mission(link, ready_timeout_s=60, check=StartCheck(1e6, None, mission))
            mon = monitor_mission(link, mission=mission)
    finally:
        sim.stop()
    assert mon.completed and len(mon.track) > 100
    flown = np.array([frame.to_xy(o, a) for _, a, o in mon.track], dtype=float).reshape(-1, 2)
    radius = VesselProfile().min_turn_radius_m
    judged = [xy] + [sailed_path(xy, SailParams(2.0, radius, r))[0] for r in (10.0, SAILED_OFF_M)]
    points = shapely.points(flown)
    d = np.min([shapely.distance(shapely.linestrings(p), points) for p in judged], axis=0)
    to_polyline = shapely.distance(shapely.linestrings(xy), points)
    with capsys.disabled():
        print(f"\nArduPilot's track against the judged paths: mean {d.mean():.1f} m, worst {d.max():.1f} m; against the "
              f"polyline alone: mean {to_polyline.mean():.1f} m, worst {to_polyline.max():.1f} m ({len(flown)} positions)")
    assert d.max() <= 10.0  # within the arrived radius of what was judged, everywhere
