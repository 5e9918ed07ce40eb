"""Long work shows progress on a terminal and stays quiet when piped; big outputs are announced."""

from __future__ import annotations

import subprocess
import sys

from tests.conftest import ROOT


def test_piped_commands_print_no_bars_or_notices(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """Through a pipe: no tqdm bars, no compile notice; `route -o` says which files it wrote."""
    out = tmp_path / "r"
    done = subprocess.run([sys.executable, "-m", "usvmission", "route", "charts/demo", "--from", "21.83,112.663",
                           "--to", "21.664787,112.753098", "-o", str(out)], cwd=ROOT, capture_output=True, text=True,
                          timeout=300)
    assert done.returncode == 0 and done.stderr == ""
    assert f"wrote {out}.geojson, {out}.png, {out}.plan" in done.stdout


def test_big_output_is_announced_with_the_alternative(capsys) -> None:  # type: ignore[no-untyped-def]
    from usvmission.cli.progress import big_output_warning

    big_output_warning("g.geojson", 49e6, "use --bbox")
    assert capsys.readouterr().err == ""
    big_output_warning("g.geojson", 150e6, "use --bbox for a smaller area")
    assert capsys.readouterr().err.strip() == "warning: g.geojson will be about 150 MB; use --bbox for a smaller area"


def test_grid_geojson_size_estimate_is_close(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """The per-cell estimate behind the warning is within 30 % of what is written."""
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.output.grid_geojson import (
        GEOJSON_BYTES_PER_CELL,
        write_grid_geojson,
    )
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    model = build_model(read_chart(ROOT / "charts" / "demo"), VesselProfile(), parse_hex_side("800 m"))
    path = tmp_path / "g.geojson"
    write_grid_geojson(model, path)
    per_cell = path.stat().st_size / model.grid.size
    assert 0.7 < per_cell / GEOJSON_BYTES_PER_CELL < 1.3, per_cell


def test_a_terminal_bar_shows_the_peak_memory_so_far(capsys) -> None:  # type: ignore[no-untyped-def]
    import re

    from usvmission.cli.progress import bar_callback, peak_memory

    assert re.fullmatch(r"peak \d+ MB", peak_memory())
    update, close = bar_callback(enabled=True)
    update("survey big", 3, 10)
    close()
    err = capsys.readouterr().err
    assert "survey big" in err and re.search(r"peak \d+ MB", err)
