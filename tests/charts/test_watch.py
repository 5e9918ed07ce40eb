"""The chart watch's words for where a vehicle is: charted depth, land, and a buoy it struck."""

from __future__ import annotations

import shapely

from tests.conftest import shared_cell
from usvmission.charts.reader import read_chart
from usvmission.charts.watch import DangerWatch
from usvmission.vessel import VesselProfile


def test_a_grounding_beside_a_charted_buoy_names_the_buoy() -> None:
    """Issue 32: a boat that hit a lighted buoy was told only "charted depth 9.1-18.2 m"."""
    watch = DangerWatch(read_chart(shared_cell("US5WA22M.000")), VesselProfile(draft_m=2.0, hazard_clearance_m=20.0))
    buoys = [f for f in watch.features if f.rule == "floating mark" and f.name]
    assert buoys
    x, y = shapely.get_coordinates(shapely.centroid(buoys[0].geometry))[0]
    lon, lat = watch.frame.to_lonlat(x + 2.0, y)
    said = watch.charted_depth(float(lat), float(lon))
    assert said.startswith(f"struck the buoy {buoys[0].name!r} ({buoys[0].object_class}, 2 m from it); charted depth")
    lon, lat = watch.frame.to_lonlat(x + 60.0, y)
    assert "buoy" not in watch.charted_depth(float(lat), float(lon))


def test_deep_water_within_the_clearance_of_the_shallows_is_not_called_shallow() -> None:
    """
    The real Rover SITL, holding at the last line end of the Ruston survey, drifted 0.1 m into the clearance band of
    the safety contour: `monitor` said "in charted depth under 1.7 m", where the depth was 9.1 m.
    """
    watch = DangerWatch(read_chart(shared_cell("US5WA22M.000")), VesselProfile())
    said = watch(47.275920, -122.460542)
    assert said is not None and "within the 30 m clearance of the safety contour" in said
    assert "in charted depth under" not in said
    assert watch(47.2790, -122.4550) is None  # open water off Ruston


def test_a_point_blocked_by_a_buoy_names_the_option_that_keeps_less_from_it() -> None:
    """Buoys are kept the hazard clearance away by default (issue 32): a point refused for one says how to keep less."""
    import pytest

    from usvmission.errors import BlockedPointError
    from usvmission.grid.model import build_model
    from usvmission.routing.anchor import anchor_point
    from usvmission.units import parse_hex_side

    chart = read_chart(shared_cell("US5WA22M.000"))
    lat, lon = 47.27839 + 0.0001, -122.41617 + 0.00015  # 16 m from Blair Waterway Lighted Buoy 2
    box = (lon - 0.01, lat - 0.006, lon + 0.01, lat + 0.006)
    model = build_model(chart, VesselProfile(), parse_hex_side("15 m"), box)
    with pytest.raises(BlockedPointError, match="16 m from BOYLAT 'Blair Waterway Lighted Buoy 2'.*--buoy-clearance-m"):
        anchor_point(model, "goal", lat, lon)
    nearer = build_model(chart, VesselProfile(buoy_clearance_m=10.0), parse_hex_side("15 m"), box)
    try:
        anchor_point(nearer, "goal", lat, lon)
    except BlockedPointError as exc:  # something else may block it, but not the buoy kept 10 m away
        assert "Blair Waterway Lighted Buoy 2" not in str(exc) and "--buoy-clearance-m" not in str(exc)
