"""Helpers every command group shares: argument types, vessel options, JSON printing, building a model."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from typing import Any

from usvmission.errors import UsvMissionError

Handler = Callable[[argparse.Namespace], int]


def latlon(text: str) -> tuple[float, float]:
    try:
        lat, lon = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not LAT,LON") from None
    if not (math.isfinite(lat) and math.isfinite(lon)) or abs(lat) > 90 or abs(lon) > 180:
        raise argparse.ArgumentTypeError(f"{text!r} is not a valid LAT,LON")
    return lat, lon


def bbox(text: str) -> tuple[float, float, float, float]:
    try:
        w, s, e, n = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not W,S,E,N") from None
    return w, s, e, n


def add_vessel_options(p: argparse.ArgumentParser) -> None:
    """--draft-m, --under-keel-m, --hazard-clearance-m (defaults from VesselProfile)."""
    from usvmission.vessel import VesselProfile

    base = VesselProfile()
    p.add_argument("--draft-m", type=float, default=None, help=f"vessel draft in metres (default {base.draft_m:g})")
    p.add_argument("--under-keel-m", type=float, default=None,
                   help=f"under-keel allowance in metres, added to the draft (default {base.under_keel_m:g})")
    p.add_argument("--hazard-clearance-m", type=float, default=None,
                   help=f"distance in metres kept from charted dangers (default {base.hazard_clearance_m:g})")


def add_vessel_args(p: argparse.ArgumentParser) -> None:
    """--hex-side and the vessel options."""
    p.add_argument("--hex-side", default="50 m", help='hex side, "50 m" or "0.002 deg" (default 50 m)')
    add_vessel_options(p)


def vessel_from_args(args: argparse.Namespace) -> Any:
    from usvmission.vessel import VesselProfile

    base = VesselProfile()
    try:
        return VesselProfile(
            draft_m=base.draft_m if args.draft_m is None else args.draft_m,
            under_keel_m=base.under_keel_m if args.under_keel_m is None else args.under_keel_m,
            hazard_clearance_m=base.hazard_clearance_m if args.hazard_clearance_m is None else args.hazard_clearance_m,
        )
    except ValueError as exc:
        raise UsvMissionError(str(exc)) from None


def print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, default=str)
    sys.stdout.write("\n")


def model_from_args(args: argparse.Namespace, square: int = 0) -> tuple[Any, dict[str, float]]:
    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.units import parse_hex_side

    side = parse_hex_side(args.hex_side)
    t0 = time.perf_counter()
    chart = read_chart(args.charts)
    t1 = time.perf_counter()
    model = build_model(chart, vessel_from_args(args), side, getattr(args, "bbox", None), square=square)
    t2 = time.perf_counter()
    return model, {"chart": t1 - t0, "grid": t2 - t1}


