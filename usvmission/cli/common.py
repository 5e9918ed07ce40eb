"""Helpers every command group shares: argument types, vessel options, JSON printing, building a model."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from usvmission.errors import InputError, UsvMissionError

Handler = Callable[[argparse.Namespace], int]


def plural(n: int, word: str) -> str:
    """``1 leg``, ``2 legs``."""
    return f"{n} {word}" if n == 1 else f"{n} {word}s"


def parse_latlon(text: str, option: str = "position") -> tuple[float, float]:
    """
    ``LAT,LON`` in decimal degrees, or InputError naming the option and why (a swapped pair is said to be one).
    """
    parts = text.split(",")
    try:
        lat, lon = (float(v) for v in parts)
    except ValueError:
        raise InputError(f"{option} {text!r}: expected LAT,LON in decimal degrees, two numbers joined by a comma "
                         "(south and west negative), e.g. 21.83,112.663") from None
    if not (math.isfinite(lat) and math.isfinite(lon)):
        raise InputError(f"{option} {text!r}: latitude and longitude must be finite numbers")
    if abs(lat) > 90:
        swap = (f"; swapped? LAT,LON puts the latitude first: {option} {lon:g},{lat:g}"
                if abs(lon) <= 90 and abs(lat) <= 180 else "")
        raise InputError(f"{option} {text!r}: latitude {lat:g} is outside -90..90{swap}")
    if abs(lon) > 180:
        raise InputError(f"{option} {text!r}: longitude {lon:g} is outside -180..180")
    return lat, lon


class LatLon(argparse.Action):
    """An option taking LAT,LON: bad values are a one-line InputError (exit 1), not argparse's usage text."""

    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        setattr(namespace, self.dest, parse_latlon(str(values), option_string or self.dest))


def bbox(text: str) -> tuple[float, float, float, float]:
    try:
        w, s, e, n = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not W,S,E,N") from None
    return w, s, e, n


def add_vessel_options(p: argparse.ArgumentParser, spec: bool = False) -> None:
    """
    --draft-m, --under-keel-m, --hazard-clearance-m, ... (defaults from VesselProfile; with ``spec``, the
    defaults are the spec's ``[vessel]`` values and the options override them).
    """
    from usvmission.vessel import VesselProfile

    base = VesselProfile()

    def default(value: float) -> str:
        return f"default: the spec's [vessel] value, else {value:g}" if spec else f"default {value:g}"

    p.add_argument("--draft-m", type=float, default=None, help=f"vessel draft in metres ({default(base.draft_m)})")
    p.add_argument("--under-keel-m", type=float, default=None,
                   help=f"under-keel allowance in metres, added to the draft ({default(base.under_keel_m)})")
    p.add_argument("--hazard-clearance-m", type=float, default=None,
                   help="distance in metres kept from land, the safety contour, structures and charted dangers "
                        f"({default(base.hazard_clearance_m)})")
    p.add_argument("--air-draft-m", type=float, default=None,
                   help="height above the waterline; bridges and overhead cables are passed only where their charted "
                        f"clearance is at least this plus {base.air_draft_margin_m:g} m ({default(base.air_draft_m)})")
    p.add_argument("--buoy-clearance-m", type=float, default=None,
                   help="distance in metres kept from buoys (default: the hazard clearance, as from any danger: "
                        "a moored buoy swings round its anchor; give less where a buoyed channel needs it)")
    p.add_argument("--berth-clearance-m", type=float, default=None,
                   help="a smaller clearance in metres the first and last legs may keep within --berth-distance-m of "
                        "their point, to leave or reach a berth alongside a pier (default: none, the full clearance)")
    p.add_argument("--berth-distance-m", type=float, default=None,
                   help=f"how far from its point a leg may keep only the berth clearance ({default(base.berth_distance_m)})")
    p.add_argument("--min-turn-radius-m", type=float, default=None,
                   help=f"the tightest turn the boat makes at cruise speed, in metres: turns are judged as sailed at "
                        f"it ({default(base.min_turn_radius_m)})")
    p.add_argument("--cruise-speed-mps", type=float, default=None,
                   help=f"cruise speed through the water, m/s ({default(base.cruise_speed_mps)})")
    p.add_argument("--zoc", action="store_true", default=None,
                   help="add each zone of confidence's depth uncertainty (M_QUAL CATZOC) to the under-keel allowance")
    p.add_argument("--area", action="append", default=[], metavar="KIND=ACTION",
                   help="area policy, e.g. entry_restricted=closed or military=allow (actions: closed, avoid, "
                        "caution, allow; repeatable; default: entry prohibited, areas to be avoided, separation zones "
                        "and unsurveyed areas closed, entry restricted, military and safety zones avoided, caution "
                        "areas, fishing, marine farms and log ponds caution)")


def add_tide_options(p: argparse.ArgumentParser) -> None:
    """--tide FILE, --depart TIME and --current SPEED@TOWARD|FILE."""
    p.add_argument("--tide", metavar="FILE", default=None,
                   help="a tide station's harmonics (JSON, as neaps/tide-database holds NOAA's) or a CSV of time, "
                        "height_m, datum: charted depths get the water the tide gives (needs --depart)")
    p.add_argument("--depart", metavar="TIME", default=None,
                   help="departure time, ISO 8601 with its zone (e.g. 2026-12-21T14:30Z), for --tide")
    p.add_argument("--current", metavar="SPEED@TOWARD|FILE", default=None,
                   help="the water's motion: SPEED_MPS@TOWARD_DEG (e.g. 0.8@45, setting toward 045 true), a CSV of "
                        "lat, lon, speed_mps, toward_deg (and time), or an ocean model's NetCDF (.nc: its surface "
                        "u/v): times and ETAs are over the ground through it (default: still water)")


def current_arg(args: argparse.Namespace, base: Any = None) -> Any:
    """The current of ``--current`` (else ``base``, a spec's)."""
    text = getattr(args, "current", None)
    if not text:
        return base
    from usvmission.tide.current import parse_current

    return parse_current(text)


def tide_args(args: argparse.Namespace, spec_file: Any = None, spec_depart_s: float | None = None) -> tuple[Any, Any]:
    """
    (tide file, departure s) of ``--tide`` / ``--depart`` over a spec's ``[tide]``; (None, None) without a tide.

    Raises
    ------
    UsvMissionError
        One given without the other.
    """
    from pathlib import Path

    from usvmission.tide.source import parse_time_s

    tide = Path(args.tide) if getattr(args, "tide", None) else spec_file
    depart = parse_time_s(args.depart, "--depart") if getattr(args, "depart", None) else spec_depart_s
    if tide is None and getattr(args, "depart", None) and not getattr(args, "ais", None):
        raise UsvMissionError("--depart needs --tide FILE (a tide station's harmonics or a CSV of heights) or --ais FILE")
    if tide is not None and depart is None:
        raise UsvMissionError("--tide needs --depart TIME (ISO 8601 with its zone, e.g. 2026-12-21T14:30Z): the tide "
                              "depends on when the boat sails")
    return tide, depart


def add_link_options(p: argparse.ArgumentParser, timeout_help: str, transfer: bool = True) -> None:
    """--connect, --signing-key, --sysid, --timeout-s; with ``transfer`` also --message-timeout-s and --retries."""
    p.add_argument("--connect", required=True, help="udpin:HOST:PORT, udpout:HOST:PORT, tcp:HOST:PORT or /dev/ttyUSB0,57600")
    p.add_argument("--signing-key", help="MAVLink 2 signing key: 64 hex digits or a file (default: unsigned)")
    p.add_argument("--sysid", type=int, default=None, metavar="N",
                   help="the vehicle's system id (SYSID_THISMAV) where several share the link (default: the only "
                        "one; a command refuses to go on when it hears another)")
    p.add_argument("--timeout-s", type=float, default=None, help=timeout_help)
    if transfer:
        p.add_argument("--message-timeout-s", type=float, default=0.0,
                       help="per-message timeout in seconds (default 0: adapted to the measured round trip, 0.1-2 s)")
        p.add_argument("--retries", type=int, default=10, help="re-sends of one message before giving up (default 10)")


def add_vessel_args(p: argparse.ArgumentParser) -> None:
    """--hex-side, the chart options and the vessel options."""
    p.add_argument("--hex-side", default="50 m", help='hex side, "50 m" or "0.002 deg" (default 50 m)')
    add_chart_options(p)
    add_vessel_options(p)


def add_chart_options(p: argparse.ArgumentParser) -> None:
    """--allow-update-gap, --max-chart-age-years."""
    p.add_argument("--allow-update-gap", action="store_true",
                   help="plan with the updates before a missing update file (GDAL stops at the gap) instead of refusing")
    p.add_argument("--max-chart-age-years", type=float, default=2.0,
                   help="warn about cells issued longer ago than this (default 2)")
    p.add_argument("--cache-dir", default=None, metavar="DIR",
                   help="where read charts and built models are kept between runs, keyed by the chart files' contents, "
                        "the vessel, the hex side and the area policy (default $USVMISSION_CACHE_DIR, else "
                        "$XDG_CACHE_HOME/usvmission or ~/.cache/usvmission)")
    p.add_argument("--no-cache", action="store_true", help="read the charts and build the model anew, keeping nothing")
    p.add_argument("--cache-max-mb", type=float, default=2048.0,
                   help="bound on the cache folder in megabytes; the least recently used entries go first (default 2048)")


def cache_from_args(args: argparse.Namespace) -> Any:
    """The disk cache a command uses (None with ``--no-cache`` or ``USVMISSION_NO_CACHE=1``), made once per command."""
    from usvmission.cache import DiskCache, default_folder
    from usvmission.cli.progress import warn

    if getattr(args, "no_cache", False) or os.environ.get("USVMISSION_NO_CACHE") == "1":
        return None
    if getattr(args, "_cache", None) is None:
        if getattr(args, "cache_max_mb", 1.0) <= 0:
            raise InputError(f"--cache-max-mb must be > 0, got {args.cache_max_mb:g}")
        folder = Path(args.cache_dir) if getattr(args, "cache_dir", None) else default_folder()
        args._cache = DiskCache(folder, int(getattr(args, "cache_max_mb", 2048.0) * 1024**2), notice=warn)
        args._chart_keys = {}
    return args._cache


def chart_from_args(args: argparse.Namespace, paths: Any = None, print_notes: bool = True) -> Any:
    """
    Read the charts a command names (quilted by scale), printing the catalogue's notes as warnings (unless the
    command reports them itself: ``print_notes`` False). With the cache, a chart read before from the same
    bytes is loaded instead.
    """
    from usvmission.charts.reader import read_chart
    from usvmission.cli.progress import warn

    sources = args.charts if paths is None else paths
    items = [sources] if isinstance(sources, (str, Path)) else list(sources)
    gap, age = getattr(args, "allow_update_gap", False), getattr(args, "max_chart_age_years", 2.0)

    def read() -> Any:
        return read_chart(items, allow_update_gap=gap, max_age_years=age)

    cache = cache_from_args(args)
    if cache is None:
        chart = read()
    else:
        key = _chart_key(args, items, gap, age)
        chart = cache.get_or_make("chart", key, read)
        args._chart_keys[id(chart)] = key
    if print_notes:
        for note in chart.notes:
            warn(note)
    return chart


def chart_key_from_args(args: argparse.Namespace) -> Any:
    """What :func:`chart_from_args` keys the command's charts by, without reading them; None without a cache."""
    if cache_from_args(args) is None:
        return None
    items = [args.charts] if isinstance(args.charts, (str, Path)) else list(args.charts)
    return _chart_key(args, items, getattr(args, "allow_update_gap", False), getattr(args, "max_chart_age_years", 2.0))


def _chart_key(args: argparse.Namespace, items: list[Any], gap: bool, age: float) -> tuple[Any, ...]:
    """The charts' key: their files' bytes (editions and updates), their paths and the reader's options (the
    files hashed once a command)."""
    from usvmission.cache import contents_key

    paths = [str(Path(i).resolve()) for i in items]
    known: dict[tuple[str, ...], str] = args.__dict__.setdefault("_contents", {})
    if tuple(paths) not in known:
        known[tuple(paths)] = contents_key(items)
    return (known[tuple(paths)], paths, gap, age)


def builder_from_args(args: argparse.Namespace) -> Any:
    """A model builder that keeps what it builds in the cache (None without a cache: build each time)."""
    cache = cache_from_args(args)
    if cache is None:
        return None
    from usvmission.grid.model import build_model
    from usvmission.kernels import preload

    def build(chart: Any, vessel: Any, side: Any, box: Any, square: int, policy: Any) -> Any:
        preload()  # a model from the cache is not built: its queries' kernels load meanwhile all the same
        key = args._chart_keys.get(id(chart))
        if key is None:  # a chart the cache did not read: nothing to key it by
            return build_model(chart, vessel, side, box, square, policy)
        return cache.get_or_make("model", (key, vessel, side, box, square, policy),
                                 lambda: build_model(chart, vessel, side, box, square, policy))

    return build


_VESSEL_OPTIONS = ("draft_m", "under_keel_m", "hazard_clearance_m", "air_draft_m", "buoy_clearance_m", "zoc",
                   "berth_clearance_m", "berth_distance_m", "min_turn_radius_m", "cruise_speed_mps")


def vessel_from_args(args: argparse.Namespace, base: Any = None) -> Any:
    """The vessel of the command line: ``base`` (default VesselProfile()) with the options given."""
    from dataclasses import replace

    from usvmission.vessel import VesselProfile

    given = {k: getattr(args, k) for k in _VESSEL_OPTIONS if getattr(args, k, None) is not None}
    try:
        return replace(base or VesselProfile(), **given)
    except ValueError as exc:
        raise UsvMissionError(str(exc)) from None


def policy_from_args(args: argparse.Namespace, base: Any = None) -> Any:
    """The area policy: ``base`` (default AreaPolicy()) with the ``--area KIND=ACTION`` pairs."""
    from dataclasses import asdict

    from usvmission.charts.rules import AreaPolicy

    values: dict[str, object] = dict(asdict(base)) if base is not None else {}
    for pair in getattr(args, "area", []) or []:
        kind, sep, action = pair.partition("=")
        if not sep:
            raise UsvMissionError(f"--area {pair!r} must be KIND=ACTION, e.g. entry_restricted=closed")
        values[kind.strip()] = float(action) if kind.strip().endswith("_factor") and _is_number(action) else action.strip()
    try:
        return AreaPolicy.from_mapping(values)
    except ValueError as exc:
        raise UsvMissionError(f"--area: {exc}") from None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def print_json(data: Any) -> None:
    json.dump(data, sys.stdout, indent=2, default=str)
    sys.stdout.write("\n")


def model_from_args(args: argparse.Namespace, square: int = 0) -> tuple[Any, dict[str, float]]:
    from usvmission.grid.model import build_model
    from usvmission.units import parse_hex_side

    side = parse_hex_side(args.hex_side)
    t0 = time.perf_counter()
    chart = chart_from_args(args)
    t1 = time.perf_counter()
    build = builder_from_args(args) or build_model
    model = build(chart, vessel_from_args(args), side, getattr(args, "bbox", None), square, policy_from_args(args))
    t2 = time.perf_counter()
    return model, {"chart": t1 - t0, "grid": t2 - t1}


