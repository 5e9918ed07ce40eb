"""
A newcomer's second hour (issue 24): help that tells the truth, messages that say what and where, files that
are written as one set and never beside the committed spec. Each test fails on the behaviour the issue found.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
import shapely

from tests.conftest import DEMO_CHART, ROOT
from usvmission.cli.main import main


def help_of(capsys, *argv: str) -> str:  # type: ignore[no-untyped-def]
    with pytest.raises(SystemExit):
        main([*argv, "--help"])
    return " ".join(capsys.readouterr().out.split())


def test_help_names_the_real_defaults(capsys) -> None:  # type: ignore[no-untyped-def]
    plan = help_of(capsys, "plan")
    assert "the spec's [vessel] value, else 1.2" in plan and "--hex-side" in plan and "out/NAME" in plan
    assert "--from-vehicle" in plan
    route = help_of(capsys, "route")
    start = route.rindex("--method {")
    method = route[start:route.index("--no-smooth", start)]
    assert "..." not in method and "square8" in method and "dijkstra (no heuristic)" in method
    assert "udpin:127.0.0.1:14550" in help_of(capsys, "sim")
    assert "wall-clock seconds for each transfer" in help_of(capsys, "upload")
    monitor = help_of(capsys, "monitor")
    assert "with it there is no deadline" in monitor and "monitor: 600" not in monitor
    assert "first heartbeat" in help_of(capsys, "start")


def test_a_spec_error_names_its_file_once(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    spec = tmp_path / "strnum.toml"
    spec.write_text(f'charts = ["{DEMO_CHART}"]\n[vessel]\ndraft_m = "x"\n[start]\nlat = 21.83\nlon = 112.663\n'
                    '[goal]\nlat = 21.66\nlon = 112.75\n')
    assert main(["plan", str(spec)]) == 1
    err = capsys.readouterr().err
    assert err.count(str(spec)) == 1 and err.count("[vessel]") == 1 and "`draft_m` must be a number" in err


def test_an_area_whose_kind_is_its_action_is_named_once() -> None:
    from usvmission.charts.rules import AreaFeature

    text = AreaFeature("CTNARE", "caution", "caution", shapely.Point(0, 0), "Shoal").describe()
    assert text == "CTNARE 'Shoal' (caution)"
    text = AreaFeature("RESARE", "entry_restricted", "avoid", shapely.Point(0, 0), restrn="8").describe()
    assert text == "RESARE (entry restricted; avoid)"


def test_the_chart_age_warning_is_printed_once_by_check(capsys, tmp_path: Path) -> None:  # type: ignore[no-untyped-def]
    from tests.conftest import shared_cell

    cell = shared_cell("US5WA22M.000")
    wp = tmp_path / "leg.waypoints"
    wp.write_text("QGC WPL 110\n0\t1\t0\t16\t0\t0\t0\t0\t47.2900\t-122.4400\t0\t1\n"
                  "1\t0\t3\t16\t0\t0\t0\t0\t47.2950\t-122.4450\t0\t1\n")
    main(["check", str(wp), str(cell)])
    out = capsys.readouterr()
    assert (out.out + out.err).count("was issued") == 1


def test_a_turn_warning_names_the_bend_and_both_radii() -> None:
    from usvmission.routing.route import unsafe_turns

    turn = SimpleNamespace(waypoint_index=3, lat_deg=21.8, lon_deg=112.7, arc_safe=False,
                           turn=SimpleNamespace(heading_change_deg=7.7, turn_radius_m=74.5))
    (line,) = unsafe_turns((turn,), 8.0)  # type: ignore[arg-type]
    assert "a 7.7 degree bend" in line and "planned radius 74.5 m" in line and "minimum turn radius 8 m" in line


def test_no_path_names_the_enclosed_point() -> None:
    """A goal inside a ring of land: the error names the goal as enclosed, not "a closed basin?"."""
    from usvmission.charts.navigable import NavigableArea
    from usvmission.errors import NoPathError
    from usvmission.geo import LocalFrame
    from usvmission.grid.costs import build_environment
    from usvmission.grid.hexgrid import HexGrid
    from usvmission.routing.search import astar

    frame = LocalFrame(0, 0, "lonlat")
    sea = shapely.box(0, 0, 100, 100)
    ring = shapely.difference(shapely.Point(70, 70).buffer(20), shapely.Point(70, 70).buffer(12))
    area = NavigableArea(frame, shapely.difference(sea, ring), ring, shapely.Polygon(), sea)
    grid = HexGrid.covering((0, 0, 100, 100), 2.0, frame)
    env = build_environment(area, grid)
    start, goal = grid.cell_of(10.0, 10.0), grid.cell_of(70.0, 70.0)
    with pytest.raises(NoPathError, match="the water reachable from (goal|start) .* so (goal|start) is enclosed") as exc:
        astar(env, (int(start[0]), int(start[1])), (int(goal[0]), int(goal[1])))
    assert "closed basin?" not in str(exc.value)


def test_plan_without_o_writes_into_out_here_not_beside_the_spec(capsys, tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    specs = tmp_path / "specs"
    specs.mkdir()
    spec = specs / "short.toml"
    spec.write_text(f'name = "short"\ncharts = ["{DEMO_CHART}"]\n[start]\nlat = 21.83\nlon = 112.663\n'
                    '[goal]\nlat = 21.81\nlon = 112.675\n')
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main(["plan", str(spec)]) == 0
    assert sorted(p.name for p in specs.iterdir()) == ["short.toml"]
    written = sorted(p.name for p in (work / "out" / "short").iterdir())
    assert "short.plan" in written and "short.json" in written and not any(n.startswith(".") for n in written)


def test_an_interrupted_plan_leaves_the_previous_set_whole(capsys, tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """Ctrl-C after the pictures and report are written but before the mission files: nothing in the folder changes."""
    out = tmp_path / "paper"
    assert main(["plan", str(ROOT / "missions" / "paper.toml"), "-o", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    import usvmission.cli.plan as cli_plan

    def interrupted(*args, **kw):  # type: ignore[no-untyped-def]
        raise KeyboardInterrupt

    monkeypatch.setattr(cli_plan, "write_mission_files", interrupted)
    assert main(["plan", str(ROOT / "missions" / "paper.toml"), "-o", str(out)]) == 130
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before  # no new file, no staging folder, no change


def test_importing_the_package_loads_no_numba() -> None:
    """``usvmission.__init__`` imports lazily, so tools that only need a name do not pay for the planner."""
    code = "import sys, usvmission; usvmission.__version__; print('numba' in sys.modules, 'shapely' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT)
    assert done.stdout.split() == ["False", "False"]
    code = "import usvmission; print(usvmission.HexSide.__name__)"
    assert subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT).stdout.strip() == "HexSide"


def test_the_licence_is_an_spdx_string() -> None:
    """setuptools >= 77 warns about the old table form on every install (and will refuse it from 2027)."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert project["project"]["license"] == "MIT"
    assert any("setuptools>=77" in r for r in project["build-system"]["requires"])


def test_a_file_set_has_no_leftovers(tmp_path: Path) -> None:
    """The staging folder of a set never stays behind, even when the folder already held other files."""
    from usvmission.atomic import file_set, write_text

    out = tmp_path / "o"
    out.mkdir()
    (out / "mine.txt").write_text("kept")
    with file_set(out) as stage:
        write_text(stage / "a.json", "{}")
    assert sorted(p.name for p in out.iterdir()) == ["a.json", "mine.txt"]
    with pytest.raises(RuntimeError), file_set(out) as stage:
        write_text(stage / "b.json", "{}")
        raise RuntimeError("boom")
    assert sorted(p.name for p in out.iterdir()) == ["a.json", "mine.txt"]
    shutil.rmtree(out)
