"""
Harmonic tide prediction from a station's constituents, by ``utide`` (the one module that imports it).

Why utide: it is the maintained Python port of Codiga's UTide, whose constituent table (146, Foreman's)
holds every one of the 37 NOAA publishes (matched here by speed, as names differ: NOAA's LAM2 is LDA2, M1 is
NO1, 2MK3 is MO3), with nodal and satellite corrections computed at the station's latitude; its only heavy
dependency, scipy, is one the project has already. uptide lacks six of NOAA's 37 (S6, OO1, LAM2, RHO, 2Q1,
2MK3). pyTMD, the second library the tests check the prediction against, carries xarray and HDF5 readers for
global models we do not need.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from usvmission.errors import TideError
from usvmission.tide.source import TideStation
from usvmission.units import iso_utc

FloatArray = npt.NDArray[np.float64]

#: Largest difference (degrees an hour) between a station's constituent speed and utide's for the same one.
SPEED_MATCH_DEG_PER_H = 2e-4
#: The span predictions are made for (seconds since 1970 UTC): 1900-2100, where the astronomical arguments hold.
VALID_FROM_S = -2208988800.0
VALID_TO_S = 4102444800.0


def check_span(t0_s: float, t1_s: float, what: str) -> None:
    """
    Refuse times outside :data:`VALID_FROM_S` .. :data:`VALID_TO_S`.

    Raises
    ------
    TideError
    """
    if not (math.isfinite(t0_s) and math.isfinite(t1_s)) or t0_s < VALID_FROM_S or t1_s > VALID_TO_S:
        raise TideError(f"{what}: {iso_utc(t0_s) if math.isfinite(t0_s) else t0_s} .. "
                        f"{iso_utc(t1_s) if math.isfinite(t1_s) else t1_s} is outside 1900-2100, the span harmonic "
                        "predictions are made for")


def predict_msl_m(station: TideStation, times_s: FloatArray) -> FloatArray:
    """
    The predicted height of the water above mean sea level at ``times_s`` (seconds since 1970 UTC).

    Raises
    ------
    TideError
        A time outside 1900-2100, or a constituent whose speed matches none utide knows (named).
    """
    t = np.atleast_1d(np.asarray(times_s, dtype=np.float64))
    if not len(t):
        return np.empty(0)
    check_span(float(t.min()), float(t.max()), f"tide station {station.name!r}")
    from utide import reconstruct
    from utide._ut_constants import ut_constants
    from utide.utilities import Bunch

    table = ut_constants.const
    speeds = np.asarray(table.freq, dtype=np.float64) * 360.0  # cycles an hour -> degrees an hour
    index = []
    for c in station.constituents:
        k = int(np.nanargmin(np.abs(speeds - c.speed_deg_per_h)))
        if not abs(speeds[k] - c.speed_deg_per_h) <= SPEED_MATCH_DEG_PER_H:
            raise TideError(f"tide station {station.name!r}: constituent {c.name} ({c.speed_deg_per_h:g} deg/h) is "
                            "not one utide predicts")
        index.append(k)
    lind = np.asarray(index, dtype=int)
    when = (t * 1e6).astype("datetime64[us]")
    opt = Bunch(twodim=False, nodiagn=True, nodsatlint=False, nodsatnone=False, gwchlint=False, gwchnone=False,
                prefilt=[], notrend=True)
    coef = Bunch(name=np.asarray(table.name)[lind], A=np.array([c.amplitude_m for c in station.constituents]),
                 g=np.array([c.phase_deg for c in station.constituents]), mean=0.0, slope=0.0,
                 aux=Bunch(frq=np.asarray(table.freq)[lind], lind=lind, reftime=719163.0 + float(t.mean()) / 86400.0,
                           lat=station.lat_deg, opt=opt))
    return np.asarray(reconstruct(when, coef, verbose=False).h, dtype=np.float64)
