"""
Tides (issue 34, part 1): what the tide buys a route, what it costs to plan with it, and how far two libraries'
predictions from the same NOAA constituents lie apart.

1. Route time: ``usvmission route`` across the bank off Burnett Inlet (US5AK3MM, charted 0-1.8 m; 1.7 m needed)
   at datum and with Point Harrington's tide departing every 2 h over a day, each a fresh process as a user runs
   it (no cache): the voyage's length and time at 2.5 m/s, against the route at datum.
2. Planning time: the same route's wall time with the tide against without it, in the same run (ratio).
3. Predictions: utide (ours) against pyTMD (GOT nodal corrections) from the same constituents, a week at 6 min,
   for the three stations in charts/tides: the largest and mean difference, all 37 constituents and the 33 whose
   definitions the two share.
4. Currents: the survey off the Severn with a current along the lines of fewest count, 0.5-2 m/s: the time over
   the ground of those lines and of lines across the current, which the planner keeps, and the saving.
"""

from __future__ import annotations

import datetime as dt
import json
import subprocess
import sys
import time
from dataclasses import replace

import numpy as np
from common import ROOT, cell, cpu_note

A, B = (56.0656745, -132.4751549), (56.0650889, -132.4675566)
TIDE = ROOT / "charts" / "tides" / "point-harrington.json"
SPEED_MPS = 2.5


def route(*extra: str) -> tuple[float, float]:
    """(distance nmi, wall s) of one route in a fresh process."""
    argv = [sys.executable, "-m", "usvmission", "route", str(cell("US5AK3MM.000")), "--from", f"{A[0]},{A[1]}",
            "--to", f"{B[0]},{B[1]}", "--hazard-clearance-m", "15", "--no-cache", "--json", *extra]
    t0 = time.perf_counter()
    out = subprocess.run(argv, capture_output=True, text=True, check=True, cwd=ROOT).stdout
    return float(json.loads(out)["distance_nmi"]), time.perf_counter() - t0


def predictions() -> None:
    import pyTMD.constituents as constituents

    from usvmission.tide.harmonic import predict_msl_m
    from usvmission.tide.source import TideStation, read_tide

    print("\npredictions, utide against pyTMD (GOT), 2026-12-21 .. 28 every 6 min: max / mean |difference| (cm)")
    print(f"{'station':42s} {'all 37':>14s} {'33 shared':>14s}")
    t0 = dt.datetime(2026, 12, 21, tzinfo=dt.UTC).timestamp()
    t = t0 + np.arange(0.0, 7 * 86400.0, 360.0)
    mjd = (t - dt.datetime(1858, 11, 17, tzinfo=dt.UTC).timestamp()) / 86400.0
    for path in sorted((ROOT / "charts" / "tides").glob("*.json")):
        station = read_tide(path)
        assert isinstance(station, TideStation)
        cols = []
        for keep in (station.constituents, tuple(c for c in station.constituents if c.name not in ("M1", "S1", "M3", "MF"))):
            ours = predict_msl_m(TideStation(station.name, "", station.lat_deg, station.lon_deg, keep, {}), t)
            ids = [{"LAM2": "lambda2", "RHO": "rho1"}.get(c.name, c.name.lower()) for c in keep]
            pu, pf, g = constituents.arguments(mjd, ids, corrections="GOT")
            theirs = (pf * np.array([c.amplitude_m for c in keep]) *
                      np.cos(np.radians(g) + pu - np.radians([c.phase_deg for c in keep]))).sum(axis=1)
            d = np.abs(ours - theirs) * 100
            cols.append(f"{d.max():5.2f} / {d.mean():4.2f}")
        print(f"{station.name:42s} {cols[0]:>14s} {cols[1]:>14s}")


def current_survey() -> None:
    """The survey off the Severn (40 m, draft 2 m, clearance 20 m) with a current along its fewest-lines heading."""
    from usvmission.planner import plan
    from usvmission.routing.network import Point
    from usvmission.spec import MissionSpec, SurveySpec
    from usvmission.tide.current import constant_current
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    ring = ((38.930, -76.455), (38.930, -76.435), (38.945, -76.435), (38.945, -76.455), (38.930, -76.455))
    print("\nsurvey off the Severn (US5MD1MC + US4MD81M, 40 m), a current setting toward 090 (along the lines of "
          "fewest count):")
    print(f"{'current m/s':>11s} {'fewest lines h':>15s} {'across h':>9s} {'kept':>18s} {'saving':>7s} {'still water h':>14s}")
    for speed in (0.5, 1.0, 1.5, 2.0):
        spec = MissionSpec("severn", (cell("US5MD1MC.000"), cell("US4MD81M.000")),
                           VesselProfile(draft_m=2.0, hazard_clearance_m=20.0), parse_hex_side("50 m"),
                           Point("start", float("nan"), float("nan")), None, (),
                           surveys=(SurveySpec("severn", ((ring,),), 40.0),), start_at_survey=True,
                           current=constant_current(speed, 90.0))
        result = plan(spec)
        c = result.surveys[0].current_choice or {}
        fewest, across = float(c["fewest_lines_s"]), float(c["across_current_s"])  # type: ignore[arg-type]
        still = plan(replace(spec, current=None)).duration_s
        print(f"{speed:11.1f} {fewest / 3600:15.2f} {across / 3600:9.2f} {c['kept']:>18s} "
              f"{max(0.0, fewest - across) / fewest:7.1%} {still / 3600:14.2f}")


def main() -> None:
    print(cpu_note())
    datum_nmi, datum_s = route()
    print(f"route across the bank at datum: {datum_nmi:.3f} nmi, {datum_nmi * 1852 / SPEED_MPS / 60:.1f} min "
          f"(planned in {datum_s:.2f} s)")
    print(f"{'depart (UTC)':22s} {'nmi':>7s} {'min':>6s} {'vs datum':>9s} {'plan s':>7s} {'vs datum':>9s}")
    ratios, times = [], []
    day = dt.datetime(2026, 12, 21, tzinfo=dt.UTC)
    for k in range(12):
        when = (day + dt.timedelta(hours=2 * k)).strftime("%Y-%m-%dT%H:%MZ")
        nmi, wall = route("--tide", str(TIDE), "--depart", when)
        ratios.append(nmi / datum_nmi)
        times.append(wall / datum_s)
        print(f"{when:22s} {nmi:7.3f} {nmi * 1852 / SPEED_MPS / 60:6.1f} {nmi / datum_nmi:9.2f} {wall:7.2f} "
              f"{wall / datum_s:9.2f}")
    print(f"voyage time with the tide / at datum: mean {np.mean(ratios):.2f}, worst {max(ratios):.2f}, best "
          f"{min(ratios):.2f}; planning time ratio mean {np.mean(times):.2f}, worst {max(times):.2f}")
    predictions()
    current_survey()


if __name__ == "__main__":
    main()
