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
    for needed in ("land", "smoothed route (waypoints)", "inclusion fence", "mission items"):
        assert needed in labels
    assert not any(t.startswith(("unnavigable", "navigable cell")) for t in labels)  # cells are the grid picture's
    assert "exclusion fence" not in labels and not any("traffic lane" in t for t in labels)  # none in this picture
    if result.tour.solver != "aco":  # the colony ran beside an exact tour: the picture says it is a comparison
        assert "for comparison only" in aco.axes[0].get_title()
        assert any("the tour flown" in t.get_text() for t in aco.axes[0].get_legend().get_texts())
    assert ax.get_xlabel() == "longitude" and "N" in texts(route)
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
    assert ax.get_xlabel() == "longitude" and ax.get_ylabel() == "latitude"
    assert all(t.get_text().endswith(" E") for t in ax.get_xticklabels())
    assert all(t.get_text().endswith(" N") for t in ax.get_yticklabels())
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
    unnavigable = np.zeros(rgba.shape[:2], dtype=bool)
    for _, colour, _ in plot.UNNAVIGABLE:
        unnavigable |= np.all(np.abs(rgba - np.asarray(colour)) < 1e-6, axis=-1)
    assert abs((unnavigable & drawn).sum() / drawn.sum() - (1 - model.env.navigable.mean())) < 0.03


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


def renderer_of(fig):  # type: ignore[no-untyped-def]
    """A renderer for measuring a saved (and closed) figure, at the figure's own dpi as when it was laid out."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    return FigureCanvasAgg(fig).get_renderer()


def _window(ax, xy):  # type: ignore[no-untyped-def]
    import numpy as np

    return ax.transData.transform(np.asarray(xy, dtype=float))


def test_route_picture_west_and_north_ticks_legend_clear_of_the_route_labels_apart(figures, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """
    US5WA22M (47 N, 122 W): ticks read "122.45 W" and "47.3 N" (not "-122.45 E"); the legend box covers no route
    point or label; no two point labels overlap; every colour the cells use has a legend entry.
    """
    import re

    import numpy as np

    from tests.conftest import shared_cell
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.output import plot
    from usvmission.routing.route import plan_route
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    chart = read_chart(shared_cell("US5WA22M.000"))
    model = build_model(chart, VesselProfile(draft_m=2.0, hazard_clearance_m=20.0), parse_hex_side("30 m"),
                        (-122.50, 47.28, -122.42, 47.3211))
    a, b = (47.32052, -122.44179), (47.3, -122.475)
    route = plan_route(model, a, b)
    labels = [("start", *map(float, model.frame.to_xy(a[1], a[0]))), ("goal", *map(float, model.frame.to_xy(b[1], b[0]))),
              ("task with a long name", *map(float, model.frame.to_xy(b[1] + 2e-4, b[0] + 1e-4)))]
    plot.route_picture(model, tmp_path / "r.png", [route.xy], labels=labels)
    fig = figures[-1]
    ax = fig.axes[0]
    xt = [t.get_text() for t in ax.get_xticklabels()]
    yt = [t.get_text() for t in ax.get_yticklabels()]
    assert xt and all(re.fullmatch(r"122\.\d+ W", t) for t in xt), xt
    assert yt and all(re.fullmatch(r"47\.\d+ N", t) for t in yt), yt
    renderer = renderer_of(fig)
    legend = ax.get_legend().get_window_extent(renderer)
    points = _window(ax, np.vstack([route.xy, [[x, y] for _, x, y in labels]]))
    assert not any(legend.contains(float(px), float(py)) for px, py in points)
    boxes = [t.get_window_extent(renderer) for t in ax.texts if getattr(t, "_usv_label", False)]
    assert len(boxes) >= 3 and not any(boxes[i].overlaps(boxes[j]) for i in range(len(boxes)) for j in range(i))
    assert not any(legend.overlaps(bx) for bx in boxes)
    from usvmission.output import palette

    used = {tuple(np.round(c, 6)) for coll in ax.collections for c in coll.get_facecolors() if c[3] > 0}
    legend_colours = {tuple(np.round(h.get_facecolor(), 6)) for h in ax.get_legend().legend_handles
                      if hasattr(h, "get_facecolor")}
    shades = {tuple(np.round(c, 6)) for c in (palette.DRYING, palette.SHALLOW, palette.MEDIUM, palette.DEEP, palette.LAND)}
    assert used & shades and (used & shades) <= legend_colours  # every depth shade drawn is explained
    assert legend.y1 < ax.get_window_extent(renderer).y0  # under the map, not beside it


def test_unnavigable_cells_are_told_apart_by_why(demo_model_m) -> None:  # type: ignore[no-untyped-def]
    """Land, too shallow and within the clearance get their own kinds, as the chart's geometry says."""
    import numpy as np
    import shapely

    from usvmission.output.plot import unnavigable_kind

    model = demo_model_m
    rows, cols = np.nonzero(~model.env.navigable)
    x, y = model.grid.centre(rows, cols)
    kind = unnavigable_kind(model, x, y)
    area = model.area
    land = shapely.contains_xy(area.land, x, y)
    assert (kind[land] == 1).all() and (kind == 2).any() and (kind == 3).any()
    assert not shapely.contains_xy(area.deep, x[kind == 2], y[kind == 2]).any()


def test_check_picture_has_furniture_names_arrows_and_apart_alarm_numbers(figures, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """A hand-drawn route across islands: every alarm numbered, no two labels overlapping, scale bar, north, names."""
    from tests.conftest import DEMO_CHART
    from usvmission.charts.reader import read_chart
    from usvmission.output.plot import check_picture
    from usvmission.routing.check import check_route
    from usvmission.vessel import VesselProfile

    pts = [(21.83, 112.663), (21.71449, 112.573625), (21.60, 112.62), (21.70, 112.73), (21.75, 112.80)]
    report = check_route(read_chart(DEMO_CHART), VesselProfile(), pts)
    assert len(report.alarms) >= 3
    check_picture(report, tmp_path / "c.png", "hand-drawn")
    fig = figures[-1]
    ax = fig.axes[0]
    words = [t.get_text() for t in ax.texts]
    numbers = [w for w in words if w.isdigit()]
    assert sorted(numbers, key=int) == [str(k) for k in range(1, len(report.alarms) + 1)]
    assert {"start", "WP1", "WP4"} <= set(words) and "N" in words
    assert sum(1 for t in ax.texts if t.get_text() == "" and getattr(t, "arrow_patch", None) is not None) >= 4
    renderer = renderer_of(fig)
    boxes = [t.get_window_extent(renderer) for t in ax.texts
             if t.get_text() and t.get_text() != "N" and not getattr(t, "_usv_sounding", False)]
    assert not any(boxes[i].overlaps(boxes[j]) for i in range(len(boxes)) for j in range(i))
    assert any(t.get_text().endswith(" N") for t in ax.get_yticklabels())
    assert any(getattr(a, "txt_label", None) is not None for a in ax.artists)  # the scale bar


def test_cells_beyond_the_model_box_are_not_called_off_the_chart(demo_chart) -> None:  # type: ignore[no-untyped-def]
    """A box inside the chart: the grid's overhang is outside the model, not "no chart" (issue 31, part 3)."""
    import numpy as np

    from usvmission.grid.model import build_model
    from usvmission.output.plot import UNNAVIGABLE, unnavigable_kind
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    model = build_model(demo_chart, VesselProfile(), parse_hex_side("300 m"), (112.60, 21.60, 112.80, 21.80))
    rows, cols = np.nonzero(~model.env.navigable)
    kind = unnavigable_kind(model, *model.grid.centre(rows, cols))
    names = [UNNAVIGABLE[k][0] for k in kind]
    assert "box" in names and "outside" not in names


def test_check_picture_shades_the_shallow_rims_the_alarms_sit_on(figures, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    """The demo chart's 0-1.7 m rims round the islands are drawn, and each safety-contour alarm lies in or on them."""
    import numpy as np

    from tests.conftest import DEMO_CHART
    from usvmission.charts.reader import read_chart
    from usvmission.output import palette
    from usvmission.output.plot import check_picture
    from usvmission.routing.check import check_route
    from usvmission.vessel import VesselProfile

    chart = read_chart(DEMO_CHART)
    pts = [(21.83, 112.663), (21.71449, 112.573625), (21.60, 112.62)]
    report = check_route(chart, VesselProfile(), pts)
    check_picture(report, tmp_path / "c.png", "rims", chart, VesselProfile())
    ax = figures[-1].axes[0]
    shallow = [c for c in ax.collections if len(c.get_facecolors()) and
               np.allclose(c.get_facecolors()[0], palette.SHALLOW)]
    assert shallow
    paths = shallow[0].get_paths()
    contour = [f for f in report.alarms if f.object_class == "DEPARE"]
    assert contour
    for f in contour:
        x, y = report.frame.to_xy(f.lon_deg, f.lat_deg)
        grown = [p for p in paths if p.contains_point((float(x), float(y)), radius=-5.0)
                 or p.contains_point((float(x), float(y)), radius=5.0)]
        assert grown, f.line()
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any(t.startswith("least depth under 1.7 m") for t in legend)
    assert any(t.startswith("limit of the water the vessel may use") for t in legend)


def test_the_north_arrow_is_drawn_over_everything(figures, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.output.plot import grid_picture
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    model = build_model(read_chart(ROOT / "charts" / "demo"), VesselProfile(), parse_hex_side("1000 m"))
    grid_picture(model, tmp_path / "g.png")
    ax = figures[-1].axes[0]
    (north,) = [t for t in ax.texts if t.get_text() == "N"]
    others = [a.get_zorder() for a in (*ax.collections, *ax.lines, *ax.images, *ax.texts) if a is not north]
    assert north.get_zorder() > max(others)
