"""The environment model as GeoJSON: one lon/lat polygon per cell with its labels."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from usvmission.atomic import atomic_path
from usvmission.grid.hexgrid import HexGrid, offset_to_cube

if TYPE_CHECKING:
    from usvmission.grid.model import Model


#: Bytes one hex cell takes in the GeoJSON written here (measured: 147 MB for 4.4e5 cells).
GEOJSON_BYTES_PER_CELL = 340


def write_grid_geojson(model: Model, path: str | Path) -> None:
    """Write every cell as a polygon feature with ``row, col, x, y, z, navigable, weight``."""
    grid = model.grid
    rows, cols = (a.ravel() for a in np.indices(grid.shape))
    cx, cy = grid.centre(rows, cols)
    off = grid.vertex_offsets()
    vx = (cx[:, None] + off[None, :, 0]).ravel()
    vy = (cy[:, None] + off[None, :, 1]).ravel()
    lon, lat = model.frame.to_lonlat(vx, vy)
    nv = off.shape[0]
    lon = np.round(lon.reshape(-1, nv), 7)
    lat = np.round(lat.reshape(-1, nv), 7)
    if isinstance(grid, HexGrid):
        x, y, z = offset_to_cube(rows, cols)
    else:
        x, y, z = cols, np.zeros_like(cols), rows
    nav = model.env.navigable.ravel()
    weight = model.env.weight.ravel()
    with atomic_path(path) as tmp, tmp.open("w", encoding="utf-8") as fh:
        fh.write('{"type":"FeatureCollection","features":[\n')
        for k in range(rows.size):
            ring = [[float(a), float(b)] for a, b in zip(lon[k], lat[k])]
            ring.append(ring[0])
            feat = {
                "type": "Feature",
                "geometry": {"type": "Polygon", "coordinates": [ring]},
                "properties": {
                    "row": int(rows[k]), "col": int(cols[k]), "x": int(x[k]), "y": int(y[k]), "z": int(z[k]),
                    "navigable": bool(nav[k]), "weight": float(weight[k]) if nav[k] else None,
                },
            }
            fh.write(("," if k else "") + json.dumps(feat, separators=(",", ":")) + "\n")
        fh.write("]}\n")
