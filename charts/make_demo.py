"""
Generate the bundled demo chart ``charts/demo/demo.gpkg``.

NOT FOR NAVIGATION. A made-up archipelago in the paper's area (21.5-22.0 N,
112.5-113.0 E) written as a GeoPackage whose layers are named after S-57 object
classes (GDAL's S57 driver cannot write cells). It is laid out so that the
paper's Table 1 points are in navigable water and straight lines between
several of them cross land, shoals or hazards.

Run: ``python charts/make_demo.py [OUT.gpkg]``. The output is deterministic.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import shapely

WEST, SOUTH, EAST, NORTH = 112.5, 21.5, 113.0, 22.0

#: (lon, lat, radius in degrees, phase): islands placed across the straight lines of Table 1 pairs.
ISLANDS = [
    (112.736, 21.702, 0.0140, 0.3),  # across start -> task 4 (the Table 2 pair)
    (112.620, 21.772, 0.0140, 1.1),  # across start -> task 1
    (112.600, 21.655, 0.0110, 2.0),  # across task 1 -> task 2
    (112.800, 21.748, 0.0190, 0.7),  # across task 3 -> task 5 and task 4 -> task 8
    (112.836, 21.870, 0.0110, 2.6),  # across task 8 -> goal
    (112.772, 21.902, 0.0090, 1.7),  # across task 6 -> goal
    (112.690, 21.560, 0.0160, 0.9),  # south
    (112.930, 21.640, 0.0200, 2.2),  # east
]
#: Standalone shoal banks (lon, lat, radius deg, DRVAL1, DRVAL2).
SHOALS = [
    (112.688, 21.630, 0.0110, 0.5, 2.0),  # across task 2 -> task 4
    (112.900, 21.850, 0.0120, 0.0, 1.0),
    (112.560, 21.860, 0.0150, 1.0, 1.5),
]
#: Hazards: (class, lon, lat, VALSOU or NaN).
HAZARDS = [
    ("UWTROC", 112.6895, 21.7905, math.nan),  # on start -> task 3
    ("UWTROC", 112.7000, 21.8500, 0.8),
    ("WRECKS", 112.8630, 21.7770, 1.0),  # on task 8 -> task 5
    ("WRECKS", 112.7600, 21.8000, 25.0),  # deep wreck: safe
    ("OBSTRN", 112.6400, 21.6200, math.nan),
]


def blob(lon: float, lat: float, r: float, phase: float, n: int = 64) -> shapely.Polygon:
    """An irregular island outline, isotropic in metres at this latitude."""
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    rad = r * (1 + 0.22 * np.sin(3 * t + phase) + 0.1 * np.cos(5 * t + 2 * phase))
    k = 1.0 / math.cos(math.radians(lat))
    return shapely.Polygon(np.column_stack([lon + k * rad * np.cos(t), lat + rad * np.sin(t)]))


def mainland() -> shapely.Polygon:
    """A wavy northern coast around 21.97 N."""
    lon = np.linspace(WEST - 0.01, EAST + 0.01, 80)
    lat = 21.972 + 0.012 * np.sin(lon * 40.0) + 0.006 * np.cos(lon * 97.0)
    ring = list(zip(lon, lat)) + [(EAST + 0.01, NORTH + 0.01), (WEST - 0.01, NORTH + 0.01)]
    return shapely.Polygon(ring)


def build() -> dict[str, list[tuple[shapely.Geometry, dict[str, float]]]]:
    """All features of the demo chart, by S-57 object class."""
    coverage = shapely.box(WEST, SOUTH, EAST, NORTH)
    islands = [blob(lon, lat, r, ph) for lon, lat, r, ph in ISLANDS]
    land = [shapely.intersection(mainland(), coverage), *islands]
    fringe = [shapely.difference(blob(lon, lat, r * 1.45, ph), isl) for (lon, lat, r, ph), isl in zip(ISLANDS, islands)]
    banks = [blob(lon, lat, r, 0.5) for lon, lat, r, _, _ in SHOALS]
    shallow = shapely.union_all([*fringe, *banks, shapely.buffer(land[0], 0.004)])
    deep = shapely.difference(shapely.difference(coverage, shapely.union_all(land)), shallow)
    south = shapely.box(WEST, SOUTH, EAST, 21.70)
    depare: list[tuple[shapely.Geometry, dict[str, float]]] = [
        (p, {"DRVAL1": 20.0, "DRVAL2": 50.0}) for p in shapely.get_parts(shapely.intersection(deep, south))
    ]
    depare += [(p, {"DRVAL1": 5.0, "DRVAL2": 20.0}) for p in shapely.get_parts(shapely.difference(deep, south))]
    ring_shallow = shapely.difference(shapely.union_all([*fringe, shapely.buffer(land[0], 0.004)]), shapely.union_all(land))
    ring_shallow = shapely.intersection(ring_shallow, coverage)
    depare += [(p, {"DRVAL1": 0.0, "DRVAL2": 2.0}) for p in shapely.get_parts(ring_shallow)]
    for (lon, lat, r, d1, d2), bank in zip(SHOALS, banks):
        depare.append((bank, {"DRVAL1": d1, "DRVAL2": d2}))
    out: dict[str, list[tuple[shapely.Geometry, dict[str, float]]]] = {
        "M_COVR": [(coverage, {"CATCOV": 1.0})],
        "LNDARE": [(p, {}) for p in land] + [(shapely.Point(112.905, 21.545), {})],
        "COALNE": [(shapely.LineString(shapely.get_coordinates(shapely.get_exterior_ring(p))), {}) for p in land],
        "DEPARE": depare,
    }
    for cls, lon, lat, valsou in HAZARDS:
        out.setdefault(cls, []).append((shapely.Point(lon, lat), {"VALSOU": valsou}))
    return out


def write(path: Path) -> None:
    """Write the demo chart as a GeoPackage (atomically)."""
    import pyogrio.raw

    tmp = path.with_suffix(".tmp.gpkg")
    tmp.unlink(missing_ok=True)
    for name, feats in build().items():
        keys = sorted({k for _, a in feats for k in a})
        geoms = shapely.to_wkb(np.array([g for g, _ in feats], dtype=object))
        data = [np.array([a.get(k, math.nan) for _, a in feats], dtype=np.float64) for k in keys]
        pyogrio.raw.write(
            str(tmp), geoms, data, keys, layer=name, driver="GPKG", geometry_type="Unknown",
            crs="EPSG:4326", append=tmp.exists(),
        )
    tmp.replace(path)


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent / "demo" / "demo.gpkg"
    target.parent.mkdir(parents=True, exist_ok=True)
    write(target)
    print(f"wrote {target}")
