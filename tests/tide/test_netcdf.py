"""A current field from an ocean model's NetCDF (CF conventions), read as a CSV field is: the surface level, the
snapshots, the land mask, names by standard_name or by the usual variable names, and one-line refusals."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from usvmission.errors import CurrentError, TideFileError
from usvmission.tide.current import constant_current, parse_current, sail_times_s

xr = pytest.importorskip("xarray")

LAT = np.array([47.25, 47.26, 47.27, 47.28])
LON = np.array([-122.45, -122.44, -122.43, -122.42, -122.41])
T0 = np.datetime64("2026-12-21T00:00:00")


def field(path: Path, *, standard: bool = True, names: tuple[str, str] = ("u", "v"), land: bool = True,
          east: float = 0.5, north: float = -0.2) -> Path:
    """Two snapshots an hour apart, two depth levels (the surface second in the file), a land corner."""
    shape = (2, 2, len(LAT), len(LON))  # time, depth, lat, lon
    u = np.full(shape, 9.0)
    v = np.full(shape, 9.0)
    u[:, 1], v[:, 1] = east, north  # the surface: depth 0.5 m
    u[1, 1] *= 2.0  # an hour later, twice as strong eastward
    if land:
        u[:, :, 0, 0] = v[:, :, 0, 0] = np.nan
    coords = {"time": [T0, T0 + np.timedelta64(1, "h")], "depth": [10.0, 0.5], "lat": LAT, "lon": LON}
    dims = ("time", "depth", "lat", "lon")
    ds = xr.Dataset({names[0]: (dims, u), names[1]: (dims, v)}, coords=coords)
    if standard:
        ds[names[0]].attrs["standard_name"] = "eastward_sea_water_velocity"
        ds[names[1]].attrs["standard_name"] = "northward_sea_water_velocity"
    ds.to_netcdf(path, engine="h5netcdf")
    return path


def test_the_surface_current_at_a_cell_and_between_snapshots(tmp_path: Path) -> None:
    current = parse_current(str(field(tmp_path / "ofs.nc")))
    t0 = float(T0.astype("datetime64[s]").astype(np.int64))
    assert current.at(47.26, -122.43, t0) == pytest.approx((0.5, -0.2))
    assert current.at(47.26, -122.43, t0 + 1800.0) == pytest.approx((0.75, -0.2))  # half way to twice as strong
    assert len(current.lat_deg) == len(LAT) * len(LON) - 1  # the land cell left out
    with pytest.raises(CurrentError, match="does not cover"):
        current.at(47.20, -122.45, t0)  # 5 km south of the grid
    with pytest.raises(CurrentError):
        current.at(47.26, -122.43, t0 + 7200.0)  # after the last snapshot


def test_a_uniform_field_times_a_leg_as_the_same_constant_current_does(tmp_path: Path) -> None:
    current = parse_current(str(field(tmp_path / "u.nc", land=False, names=("uo", "vo"), standard=False)))
    t0 = float(T0.astype("datetime64[s]").astype(np.int64))
    leg = [(47.255, -122.445), (47.275, -122.415)]
    # the first snapshot only: the leg is sailed within its first minutes, before the field has changed much
    one = current.__class__(current.lat_deg, current.lon_deg, current.east_mps[:1], current.north_mps[:1],
                            current.times_s[:1], current.name, current.reach_m)
    still = constant_current(float(np.hypot(0.5, -0.2)), float(np.degrees(np.arctan2(0.5, -0.2)) % 360))
    assert sail_times_s(leg, t0, 2.0, one)[0][1] == pytest.approx(sail_times_s(leg, t0, 2.0, still)[0][1], rel=1e-6)


def test_bad_netcdf_files_are_refused_in_one_line(tmp_path: Path) -> None:
    junk = tmp_path / "junk.nc"
    junk.write_text("not netcdf")
    with pytest.raises(TideFileError, match="cannot read current file .*junk.nc as NetCDF"):
        parse_current(str(junk))
    other = tmp_path / "salt.nc"
    xr.Dataset({"salinity": (("lat", "lon"), np.zeros((2, 2)))}, coords={"lat": [0.0, 1.0], "lon": [0.0, 1.0]}) \
        .to_netcdf(other, engine="h5netcdf")
    with pytest.raises(TideFileError, match="no eastward and northward sea water velocity.*it has salinity"):
        parse_current(str(other))
    dry = field(tmp_path / "dry.nc")
    ds = xr.open_dataset(dry).load()
    ds["u"][:] = np.nan
    ds.to_netcdf(tmp_path / "all-land.nc", engine="h5netcdf")
    with pytest.raises(TideFileError, match="no cell has a current"):
        parse_current(str(tmp_path / "all-land.nc"))
    for err in (TideFileError,):
        assert "\n" not in str(err("x"))
