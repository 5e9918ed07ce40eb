"""
Coordinate frames: WGS84 lon/lat and the planner's local plane.

The planner works in a plane. The default plane is a transverse Mercator
projection centred on the area (metres, nearly conformal and isotropic over a
chart); the paper's plane is plain lon/lat degrees. Both are a
:class:`LocalFrame`, and pyproj is always used with ``always_xy=True``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Literal

import numpy as np
import numpy.typing as npt
import shapely
from pyproj import Geod, Transformer

FloatArray = npt.NDArray[np.float64]
_GEOD = Geod(ellps="WGS84")
METRES_PER_NMI = 1852.0


@dataclass(frozen=True)
class LocalFrame:
    """
    A plane to plan in, with its conversion to and from lon/lat.

    Parameters
    ----------
    lon0_deg, lat0_deg
        Centre of the projection.
    kind
        ``"tmerc"`` for metres, ``"lonlat"`` for the paper's degree plane.
    """

    lon0_deg: float
    lat0_deg: float
    kind: Literal["tmerc", "lonlat"] = "tmerc"
    _fwd: Transformer | None = field(default=None, repr=False, compare=False)
    _inv: Transformer | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        if self.kind == "tmerc":
            proj = (
                f"+proj=tmerc +lat_0={self.lat0_deg} +lon_0={self.lon0_deg} "
                "+k=1 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs"
            )
            object.__setattr__(self, "_fwd", Transformer.from_crs("EPSG:4326", proj, always_xy=True))
            object.__setattr__(self, "_inv", Transformer.from_crs(proj, "EPSG:4326", always_xy=True))

    @property
    def unit(self) -> str:
        """The plane's length unit, ``"m"`` or ``"deg"``."""
        return "m" if self.kind == "tmerc" else "deg"

    def to_xy(self, lon: npt.ArrayLike, lat: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Project lon/lat (degrees) into the plane."""
        lon_a = np.asarray(lon, dtype=np.float64)
        lat_a = np.asarray(lat, dtype=np.float64)
        if self._fwd is None:
            return lon_a.copy(), lat_a.copy()
        x, y = self._fwd.transform(lon_a, lat_a)
        return np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)

    def to_lonlat(self, x: npt.ArrayLike, y: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Unproject plane coordinates to lon/lat (degrees)."""
        x_a = np.asarray(x, dtype=np.float64)
        y_a = np.asarray(y, dtype=np.float64)
        if self._inv is None:
            return x_a.copy(), y_a.copy()
        lon, lat = self._inv.transform(x_a, y_a)
        return np.asarray(lon, dtype=np.float64), np.asarray(lat, dtype=np.float64)

    def geometry_to_xy(self, geom: shapely.Geometry) -> shapely.Geometry:
        """Project a lon/lat shapely geometry into the plane."""
        if self._fwd is None:
            return geom
        return shapely.transform(geom, lambda c: np.column_stack(self.to_xy(c[:, 0], c[:, 1])))

    def geometry_to_lonlat(self, geom: shapely.Geometry) -> shapely.Geometry:
        """Unproject a plane geometry to lon/lat."""
        if self._inv is None:
            return geom
        return shapely.transform(geom, lambda c: np.column_stack(self.to_lonlat(c[:, 0], c[:, 1])))


@lru_cache(maxsize=64)
def _cached_frame(lon0_deg: float, lat0_deg: float) -> LocalFrame:
    return LocalFrame(lon0_deg, lat0_deg, "tmerc")


def metric_frame(lon0_deg: float, lat0_deg: float) -> LocalFrame:
    """A transverse Mercator frame in metres centred on a point (rounded to 1e-4 deg and cached)."""
    return _cached_frame(round(float(lon0_deg), 4), round(float(lat0_deg), 4))


def geodesic_length_m(lon: npt.ArrayLike, lat: npt.ArrayLike) -> float:
    """Length of a lon/lat polyline along the WGS84 ellipsoid, in metres."""
    lon_a = np.asarray(lon, dtype=np.float64)
    lat_a = np.asarray(lat, dtype=np.float64)
    if lon_a.size < 2:
        return 0.0
    return float(_GEOD.line_length(lon_a, lat_a))


def geodesic_distance_m(lon1: float, lat1: float, lon2: float, lat2: float) -> float:
    """Distance between two lon/lat points along the WGS84 ellipsoid, in metres."""
    return float(_GEOD.inv(lon1, lat1, lon2, lat2)[2])


def geodesic_distances_m(lon: npt.ArrayLike, lat: npt.ArrayLike, lon2: npt.ArrayLike, lat2: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Distances between lon/lat points, pair by pair (arrays broadcast), along the WGS84 ellipsoid, in metres."""
    a, b, c, d = np.broadcast_arrays(*(np.asarray(v, dtype=np.float64) for v in (lon, lat, lon2, lat2)))
    return np.asarray(_GEOD.inv(a, b, c, d)[2], dtype=np.float64)


def geodesic_area_km2(geom: shapely.Geometry) -> float:
    """Area of a lon/lat polygon (or multipolygon) on the WGS84 ellipsoid, in square kilometres."""
    if shapely.is_empty(geom):
        return 0.0
    area, _ = _GEOD.geometry_area_perimeter(geom)
    return abs(float(area)) / 1e6
