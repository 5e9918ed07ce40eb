"""
The environment model as a GeoPackage: one lon/lat polygon per cell, written in chunks.

For grids too big for GeoJSON (340 bytes a cell, one text file held by most readers in memory): the cells
go to a ``cells`` layer a million at a time, so memory stays bounded whatever the cell count, and QGIS or
GDAL read the result with a spatial index.
"""

from __future__ import annotations

import shutil
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.atomic import atomic_path
from usvmission.charts.reader import write_vector_layer
from usvmission.grid.hexgrid import HexGrid, offset_to_cube

if TYPE_CHECKING:
    from usvmission.grid.model import Model

CHUNK_CELLS = 1_000_000


def write_grid_gpkg(model: Model, path: str | Path, progress: Callable[[int, int], None] | None = None) -> None:
    """Write every cell with ``row, col, x, y, z, navigable, weight`` (weight NaN where unnavigable)."""
    grid = model.grid
    off = grid.vertex_offsets()
    total = grid.size
    weights = model.env.cost_table
    with atomic_path(path) as tmp:
        work = tmp.with_name(tmp.name + ".building.gpkg")
        try:
            for start in range(0, total, CHUNK_CELLS):
                idx = np.arange(start, min(start + CHUNK_CELLS, total), dtype=np.int64)
                rows, cols = idx // grid.ncols, idx % grid.ncols
                cx, cy = grid.centre(rows, cols)
                vx = cx[:, None] + off[None, :, 0]
                vy = cy[:, None] + off[None, :, 1]
                lon, lat = model.frame.to_lonlat(vx.ravel(), vy.ravel())
                ring = np.stack([lon.reshape(vx.shape), lat.reshape(vx.shape)], axis=-1)
                ring = np.concatenate([ring, ring[:, :1]], axis=1)
                polys = shapely.polygons(ring)
                if isinstance(grid, HexGrid):
                    x, y, z = offset_to_cube(rows, cols)
                else:
                    x, y, z = cols, np.zeros_like(cols), rows
                nav = model.env.navigable[rows, cols]
                w = np.where(nav, weights[model.env.cost_class[rows, cols]], np.nan)
                fields: dict[str, npt.NDArray[Any]] = {"row": rows.astype(np.int32), "col": cols.astype(np.int32), "x": x.astype(np.int32),
                          "y": y.astype(np.int32), "z": z.astype(np.int32), "navigable": nav.astype(np.int8),
                          "weight": w.astype(np.float64)}
                write_vector_layer(work, "cells", shapely.to_wkb(polys), fields, append=start > 0)
                if progress:
                    progress(int(idx[-1]) + 1, total)
            shutil.move(str(work), str(tmp))
        finally:
            if work.exists():
                work.unlink()
