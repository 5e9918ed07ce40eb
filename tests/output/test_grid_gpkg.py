"""The grid as a GeoPackage, written in chunks: every cell once, the labels as the model has them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyogrio
import shapely

from usvmission.output import grid_gpkg


def test_every_cell_once_with_its_labels(demo_model_m, tmp_path: Path, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    monkeypatch.setattr(grid_gpkg, "CHUNK_CELLS", 7_001)  # several chunks, the last one short
    path = tmp_path / "grid.gpkg"
    grid_gpkg.write_grid_gpkg(demo_model_m, path)
    meta, _, wkb, values = pyogrio.raw.read(path, layer="cells")
    data = dict(zip(meta["fields"], values))
    model = demo_model_m
    assert len(wkb) == model.grid.size
    order = np.lexsort((data["col"], data["row"]))
    rows, cols = data["row"][order], data["col"][order]
    assert (rows * model.grid.ncols + cols == np.arange(model.grid.size)).all()
    assert (data["navigable"][order].astype(bool) == model.env.navigable.ravel()).all()
    w = data["weight"][order]
    nav = model.env.navigable.ravel()
    assert np.allclose(w[nav], model.env.weight.ravel()[nav]) and np.isnan(w[~nav]).all()
    # each polygon holds its cell's centre (lon/lat)
    k = np.random.default_rng(0).integers(0, model.grid.size, 50)
    lon, lat = model.frame.to_lonlat(*model.grid.centre(rows[k], cols[k]))
    polys = shapely.from_wkb(np.asarray(wkb, dtype=object)[order][k])
    assert shapely.contains_xy(polys, lon, lat).all()
    assert not list(tmp_path.glob("*.building*"))
