"""
Mission specs (TOML): what to plan.

::

    name = "demo"
    charts = ["../charts/demo"]          # files or folders, relative to the spec
    [vessel]                             # VesselProfile fields
    draft_m = 1.2
    [grid]
    hex_side = "50 m"                    # or "0.002 deg"
    bbox = [112.5, 21.5, 113.0, 22.0]    # optional W, S, E, N
    [start]
    lat = 21.83
    lon = 112.663
    [goal]
    lat = 21.9256
    lon = 112.8218
    [[task]]
    name = "1"
    lat = 21.714490
    lon = 112.573625
    dwell_s = 0
    [tour]
    solver = "auto"                      # auto | exact | aco
    seed = 0
    cost = "distance"                    # distance (nmi) | sailing (eq. 16)
    [mission]                            # export settings (see usvmission.mission)
    item_limit = 655
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from usvmission.errors import SpecError
from usvmission.routing.network import Point
from usvmission.units import HexSide, parse_hex_side
from usvmission.vessel import VesselProfile

_TOP_KEYS = {"name", "charts", "vessel", "grid", "start", "goal", "task", "tour", "mission", "sim"}


@dataclass(frozen=True)
class MissionSpec:
    """A parsed mission spec."""

    name: str
    charts: tuple[Path, ...]
    vessel: VesselProfile
    hex_side: HexSide
    start: Point
    goal: Point
    tasks: tuple[Point, ...]
    solver: str = "auto"
    seed: int = 0
    cost: str = "distance"
    bbox: tuple[float, float, float, float] | None = None
    mission: dict[str, Any] = field(default_factory=dict)
    source: Path | None = None

    @property
    def points(self) -> tuple[Point, ...]:
        """Start, tasks, goal: the order of the cost matrix."""
        return (self.start, *self.tasks, self.goal)


def _point(data: Any, key: str, default_name: str) -> Point:
    if not isinstance(data, dict):
        raise SpecError(f"[{key}] must be a table with lat and lon")
    try:
        lat, lon = float(data["lat"]), float(data["lon"])
    except KeyError as exc:
        raise SpecError(f"[{key}] is missing {exc.args[0]!r}") from None
    except (TypeError, ValueError):
        raise SpecError(f"[{key}] lat/lon must be numbers") from None
    if not (math.isfinite(lat) and math.isfinite(lon) and abs(lat) <= 90 and abs(lon) <= 180):
        raise SpecError(f"[{key}] has an invalid position ({lat}, {lon})")
    dwell = float(data.get("dwell_s", 0.0))
    if not (math.isfinite(dwell) and dwell >= 0):
        raise SpecError(f"[{key}] dwell_s must be >= 0")
    return Point(str(data.get("name", default_name)), lat, lon, dwell)


def load_spec(path: str | Path) -> MissionSpec:
    """
    Read a mission spec; paths in it are relative to the spec file.

    Raises
    ------
    SpecError
        The file is missing, not TOML, or a key is missing or malformed.
    """
    src = Path(path)
    try:
        data = tomllib.loads(src.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SpecError(f"cannot read spec {src}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{src} is not valid TOML: {exc}") from None
    unknown = set(data) - _TOP_KEYS
    if unknown:
        raise SpecError(f"{src}: unknown key(s) {sorted(unknown)}; supported: {sorted(_TOP_KEYS)}")
    charts = data.get("charts")
    if not isinstance(charts, list) or not charts:
        raise SpecError(f"{src}: 'charts' must be a non-empty list of chart files or folders")
    base = src.parent
    try:
        vessel = VesselProfile(**data.get("vessel", {}))
    except TypeError as exc:
        raise SpecError(f"{src}: [vessel] {exc}") from None
    except ValueError as exc:
        raise SpecError(f"{src}: [vessel] {exc}") from None
    grid = data.get("grid", {})
    try:
        side = parse_hex_side(grid.get("hex_side", "50 m"))
    except ValueError as exc:
        raise SpecError(f"{src}: [grid] {exc}") from None
    bbox = grid.get("bbox")
    if bbox is not None and (not isinstance(bbox, list) or len(bbox) != 4):
        raise SpecError(f"{src}: [grid] bbox must be [W, S, E, N]")
    tasks_raw = data.get("task", [])
    if not isinstance(tasks_raw, list):
        raise SpecError(f"{src}: tasks are given as [[task]] tables")
    tasks = tuple(_point(t, f"task {k + 1}", str(k + 1)) for k, t in enumerate(tasks_raw))
    tour = data.get("tour", {})
    solver = str(tour.get("solver", "auto"))
    if solver not in ("auto", "exact", "aco"):
        raise SpecError(f"{src}: [tour] solver is {solver!r}; supported: auto, exact, aco")
    cost = str(tour.get("cost", "distance"))
    if cost not in ("distance", "sailing"):
        raise SpecError(f"{src}: [tour] cost is {cost!r}; supported: distance, sailing")
    names = [t.name for t in tasks]
    if len(set(names)) != len(names):
        raise SpecError(f"{src}: task names must be unique, got {names}")
    return MissionSpec(
        name=str(data.get("name", src.stem)),
        charts=tuple(base / str(c) for c in charts),
        vessel=vessel,
        hex_side=side,
        start=_point(data.get("start"), "start", "start"),
        goal=_point(data.get("goal"), "goal", "goal"),
        tasks=tasks,
        solver=solver,
        seed=int(tour.get("seed", 0)),
        cost=cost,
        bbox=tuple(float(v) for v in bbox) if bbox else None,  # type: ignore[arg-type]
        mission=dict(data.get("mission", {})),
        source=src,
    )
