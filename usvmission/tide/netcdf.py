"""
A current field from NetCDF, as ocean models publish it (NOAA's OFS, Copernicus Marine, HYCOM): the only xarray user.

The eastward and northward velocities are found by their CF ``standard_name`` (``eastward_sea_water_velocity``,
``surface_eastward_sea_water_velocity``, ...) or, failing that, by a usual variable name (``u``/``v``, ``uo``/``vo``,
``water_u``/``water_v``, ``ucur``/``vcur``). Latitude and longitude are 1-D (a regular grid) or 2-D (a curvilinear
one); a depth axis is cut at its shallowest level, the one a boat sails in; a time axis gives snapshots (linear in
time between them, as a CSV field's). Cells without water (a model's land mask, NaN) are left out, and a place more
than one and a half grid cells from every wet cell is not covered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from usvmission.errors import TideFileError
from usvmission.geo import geodesic_distances_m

FloatArray = npt.NDArray[np.float64]

EAST_STANDARD = ("eastward_sea_water_velocity", "surface_eastward_sea_water_velocity",
                 "eastward_sea_water_velocity_assuming_no_tide", "baroclinic_eastward_sea_water_velocity")
NORTH_STANDARD = ("northward_sea_water_velocity", "surface_northward_sea_water_velocity",
                  "northward_sea_water_velocity_assuming_no_tide", "baroclinic_northward_sea_water_velocity")
EAST_NAMES = ("u", "uo", "water_u", "ucur", "u_surface", "east_mps")
NORTH_NAMES = ("v", "vo", "water_v", "vcur", "v_surface", "north_mps")
#: Names of a depth (or model level) axis, cut at its shallowest level.
DEPTH_DIMS = ("depth", "z", "lev", "level", "s_rho", "sigma", "siglay", "deptht")
#: A place farther than this many grid cells from every wet cell is not covered.
REACH_CELLS = 1.5


@dataclass(frozen=True)
class CurrentField:
    """A surface current field as read: the wet cells' positions, ``(east, north)`` m/s at each of ``times_s``
    (snapshots, cells), and how far from a cell it still holds."""

    lat_deg: FloatArray
    lon_deg: FloatArray
    east_mps: FloatArray
    north_mps: FloatArray
    times_s: FloatArray
    reach_m: float


def _velocity(ds: Any, standard: tuple[str, ...], names: tuple[str, ...]) -> str | None:
    for var in ds.data_vars:
        if ds[var].attrs.get("standard_name") in standard:
            return str(var)
    return next((n for n in names if n in ds.data_vars), None)


def _coordinate(ds: Any, var: Any, standard: str, names: tuple[str, ...]) -> Any:
    for name in (*var.coords, *ds.coords, *ds.data_vars):
        if ds[name].attrs.get("standard_name") == standard or str(name).lower() in names:
            return ds[name]
    return None


def read_current_netcdf(path: str | Path) -> CurrentField:
    """
    The surface current of a NetCDF file (:class:`~usvmission.tide.current.Current` is made of it).

    Raises
    ------
    TideFileError
        No xarray, an unreadable file, no velocities or coordinates found, or no wet cell.
    """
    p = Path(path)
    try:
        import xarray as xr
    except ImportError:
        raise TideFileError(f"current file {p}: NetCDF needs xarray, h5netcdf and h5py (pip install "
                            "'usvmission[netcdf]')") from None
    try:
        ds = xr.open_dataset(p)
    except (OSError, ValueError, KeyError, TypeError, RuntimeError) as exc:  # h5py and the decoders raise all of these
        why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise TideFileError(f"cannot read current file {p} as NetCDF: {why}") from None
    with ds:
        east_name = _velocity(ds, EAST_STANDARD, EAST_NAMES)
        north_name = _velocity(ds, NORTH_STANDARD, NORTH_NAMES)
        if east_name is None or north_name is None:
            raise TideFileError(f"current file {p}: no eastward and northward sea water velocity (by CF standard_name, "
                                f"or named {'/'.join(EAST_NAMES)} and {'/'.join(NORTH_NAMES)}); it has "
                                f"{', '.join(map(str, ds.data_vars)) or 'no variables'}")
        east, north = ds[east_name], ds[north_name]
        for dim in east.dims:
            if str(dim).lower() in DEPTH_DIMS:
                depth = ds[dim].values if dim in ds.coords else np.arange(east.sizes[dim])
                top = int(np.nanargmin(np.abs(np.asarray(depth, dtype=float))))
                east, north = east.isel({dim: top}), north.isel({dim: top})
        lat = _coordinate(ds, east, "latitude", ("lat", "latitude", "nav_lat", "lat_rho"))
        lon = _coordinate(ds, east, "longitude", ("lon", "longitude", "nav_lon", "lon_rho"))
        if lat is None or lon is None:
            raise TideFileError(f"current file {p}: no latitude and longitude coordinates for {east_name}")
        time_dim = next((d for d in east.dims if str(d).lower() in ("time", "ocean_time", "t")), None)
        east_t = east.transpose(time_dim, ...) if time_dim else east.expand_dims("_snapshot")
        north_t = north.transpose(time_dim, ...) if time_dim else north.expand_dims("_snapshot")
        if time_dim is not None:
            stamps = np.asarray(ds[time_dim].values)
            if not np.issubdtype(stamps.dtype, np.datetime64):
                raise TideFileError(f"current file {p}: its {time_dim} has no CF time units (seconds since ...)")
            times = (stamps.astype("datetime64[ms]").astype(np.int64) / 1000.0).astype(np.float64)
        else:
            times = np.zeros(1)
        la, lo = np.asarray(lat.values, dtype=float), np.asarray(lon.values, dtype=float)
        if la.ndim == 1 and lo.ndim == 1:
            lo, la = np.meshgrid(lo, la)
        lon180 = (lo + 180.0) % 360.0 - 180.0  # 0..360 models
        e = np.asarray(east_t.values, dtype=float).reshape(len(times), -1)
        n = np.asarray(north_t.values, dtype=float).reshape(len(times), -1)
    if e.shape[1] != la.size:
        raise TideFileError(f"current file {p}: {east_name} is not on its latitude/longitude grid")
    wet = np.isfinite(e).all(axis=0) & np.isfinite(n).all(axis=0)
    if not wet.any():
        raise TideFileError(f"current file {p}: no cell has a current at every time (all land?)")
    flat_lat, flat_lon = la.ravel()[wet], lon180.ravel()[wet]
    order = np.argsort(times)
    return CurrentField(flat_lat, flat_lon, e[order][:, wet], n[order][:, wet], times[order],
                        REACH_CELLS * _cell_m(la, lon180))


def _cell_m(lat: np.ndarray, lon: np.ndarray) -> float:
    """A grid cell's size (m): the distance to the next cell along each axis, the larger, at the grid's middle."""
    i, j = (max(0, s // 2 - 1) for s in lat.shape) if lat.ndim == 2 else (0, 0)
    steps = []
    if lat.ndim == 2 and lat.shape[0] > 1:
        steps.append(float(geodesic_distances_m(lon[i, j], lat[i, j], lon[i + 1:i + 2, j], lat[i + 1:i + 2, j])[0]))
    if lat.ndim == 2 and lat.shape[1] > 1:
        steps.append(float(geodesic_distances_m(lon[i, j], lat[i, j], lon[i, j + 1:j + 2], lat[i, j + 1:j + 2])[0]))
    return max(steps) if steps and all(math.isfinite(s) for s in steps) else 3000.0
