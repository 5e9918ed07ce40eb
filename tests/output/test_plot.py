"""Pictures a user reads without the code: legend, map furniture or lon/lat axes, labelled visits, units."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from tests.conftest import ROOT


@pytest.fixture()
def figures(monkeypatch):  # type: ignore[no-untyped-def]
    """Every figure saved, captured before it is closed."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    saved: list[Any] = []
    original = Figure.savefig

    def capture(self, *args, **kw):  # type: ignore[no-untyped-def]
        saved.append(self)
        return original(self, *args, **kw)

    monkeypatch.setattr(Figure, "savefig", capture)
    return saved


def texts(fig: Any) -> list[str]:
    return [t.get_text() for ax in fig.axes for t in ax.texts]


def test_plan_pictures(figures, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from usvmission.mission.export import mission_from_plan
    from usvmission.mission.formats.geojson import mission_features
    from usvmission.mission.items import MissionParams
    from usvmission.output.report import write_plan_outputs
    from usvmission.planner import plan
    from usvmission.spec import load_spec

    result = plan(load_spec(ROOT / "missions" / "paper.toml"))
    mission, _ = mission_from_plan(result, MissionParams())
    files = write_plan_outputs(result, tmp_path, mission_features(mission))
    assert files["png"].stat().st_size > 10_000
    route, aco = figures
    ax = route.axes[0]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    for needed in ("charted land", "unnavigable cell", "smoothed route (waypoints)", "inclusion fence", "mission items"):
        assert needed in labels
    assert "north up" in ax.get_xlabel() and "N" in texts(route)
    assert any(t.endswith(" km") or t.endswith(" m") for t in (c.get_text() for c in route.findobj(lambda o: hasattr(o, "get_text"))))
    names = texts(route)
    assert "start" in names and "goal" in names and "visit 1: 6" in names and not any(":" in n and "visit" not in n for n in names)
    assert "(nmi)" in aco.axes[0].get_ylabel() and aco.axes[0].get_xlabel().startswith("iteration")


def test_grid_picture_in_degrees_has_lonlat_axes(figures, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.output.plot import grid_picture
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    model = build_model(read_chart(ROOT / "charts" / "demo"), VesselProfile(), parse_hex_side("0.01 deg"))
    grid_picture(model, tmp_path / "g.png")
    ax = figures[0].axes[0]
    assert ax.get_xlabel() == "longitude (deg E)" and ax.get_ylabel() == "latitude (deg N)"
    assert ax.get_legend() is not None


@pytest.mark.parametrize("span_m, bar_m", [(50_000, 10_000), (7_300, 1_000), (130, 20), (0.9, 0.1)])
def test_scale_bar_is_a_round_fifth(span_m: float, bar_m: float) -> None:
    from usvmission.output.plot import _nice_length_m

    assert _nice_length_m(span_m) == pytest.approx(bar_m)


def test_big_grids_are_drawn_as_a_screen_raster(figures, tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Above the polygon limit the cells become one image of bounded size whose dark share is the unnavigable share."""
    import numpy as np

    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.output import plot
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    model = build_model(read_chart(ROOT / "charts" / "demo"), VesselProfile(), parse_hex_side("300 m"))
    monkeypatch.setattr(plot, "_MAX_POLYGONS", 100)
    monkeypatch.setattr(plot, "_RASTER_PX", 400)
    plot.grid_picture(model, tmp_path / "g.png")
    (image,) = figures[0].axes[0].images
    rgba = np.asarray(image.get_array())
    assert max(rgba.shape[:2]) == 400
    drawn = rgba[..., 3] > 0
    dark = (rgba[..., 0] < 0.1) & drawn
    assert abs(dark.sum() / drawn.sum() - (1 - model.env.navigable.mean())) < 0.03


def test_quilted_grid_picture_labels_where_each_cell_governs(figures, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from tests.conftest import shared_cell
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.output.plot import grid_picture
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    chart = read_chart([shared_cell("US4MD81M.000"), shared_cell("US5MD1MC.000")])
    model = build_model(chart, VesselProfile(draft_m=2.0, hazard_clearance_m=20.0), parse_hex_side("100 m"),
                        (-76.56, 38.88, -76.38, 39.03))
    grid_picture(model, tmp_path / "q.png")
    labels = texts(figures[-1])
    assert any(t.startswith("US5MD1MC: band 5, 1:12,000") for t in labels)
    assert any(t.startswith("US4MD81M: band 4, 1:80,000") for t in labels)
    legend = [t.get_text() for t in figures[-1].axes[0].get_legend().get_texts()]
    assert "where each cell governs (band, scale)" in legend and any("caution area" in t for t in legend)


def test_route_picture_shows_the_lane_and_its_direction(figures, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from tests.conftest import shared_cell
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.output.plot import route_picture
    from usvmission.routing.route import plan_route
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    chart = read_chart(shared_cell("US5WA22M.000"))
    model = build_model(chart, VesselProfile(draft_m=2.0, hazard_clearance_m=20.0), parse_hex_side("30 m"),
                        (-122.50, 47.28, -122.42, 47.3211))
    route = plan_route(model, (47.32052, -122.44179), (47.3, -122.475))
    route_picture(model, tmp_path / "r.png", [route.xy])
    legend = [t.get_text() for t in figures[-1].axes[0].get_legend().get_texts()]
    assert "traffic lane (arrow: direction of traffic)" in legend
    arrows = [t for t in figures[-1].axes[0].texts if getattr(t, "arrow_patch", None) is not None and t.get_text() == ""]
    assert arrows  # the lane's ORIENT drawn as an arrow
