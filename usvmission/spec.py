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
    [start]                              # with a [[survey]] optional: then the first line's start
    lat = 21.83
    lon = 112.663
    [goal]                               # with a [[survey]] optional: then where the last visit ends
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
    [areas]                              # AreaPolicy: closed | avoid | caution | allow per kind
    entry_restricted = "closed"
    [[survey]]                           # survey areas, toured with the tasks (usvmission.routing.survey)
    name = "harbour"
    polygon = [[21.80, 112.66], [21.80, 112.68], [21.81, 112.68], [21.80, 112.66]]  # or area = "file.geojson"
    line_spacing_m = 25                  # or swath_angle_deg = 120 (and overlap = 0.1)
    heading_deg = "auto"                 # "auto", "contour" (along the depth contours) or degrees true
    line_start = "DO_SET_RELAY,0,1"      # optional: a command at each line's start (and line_end at its end)
    [mission]                            # export settings (see usvmission.mission)
    item_limit = 655
    [tide]                               # optional: depths at the tide of the voyage (usvmission.tide)
    file = "tides/station.json"          # a neaps/tide-database station, or a CSV of time, height_m, datum
    depart = "2026-12-21T14:30Z"
"""

from __future__ import annotations

import difflib
import math
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from usvmission.charts.rules import AreaPolicy
from usvmission.errors import SpecError
from usvmission.mission.actions import LineAction, parse_line_action
from usvmission.routing.network import Point
from usvmission.tide.current import Current
from usvmission.units import HexSide, parse_hex_side
from usvmission.vessel import VesselProfile

_TOP_KEYS = ("name", "charts", "vessel", "grid", "start", "goal", "task", "survey", "tour", "mission", "areas", "tide", "current",
             "boat", "fleet")
_SURVEY_KEYS = ("name", "polygon", "area", "line_spacing_m", "swath_angle_deg", "overlap", "heading_deg", "lead_in_m",
                "run_out_m", "cross_spacing_m", "perimeter", "line_start", "line_end")
_POINT_KEYS = ("name", "lat", "lon", "dwell_s")
_START_KEYS = (*_POINT_KEYS, "from_vehicle")
_GRID_KEYS = ("hex_side", "bbox")
_TOUR_KEYS = ("solver", "seed", "cost")


@dataclass(frozen=True)
class SurveySpec:
    """A ``[[survey]]`` table: an area and how to lay its lines (see :class:`~usvmission.routing.survey.SurveyParams`)."""

    name: str
    #: The area's polygons, each its rings (outer first, then holes) of (lat, lon) points, closed.
    area_latlon: tuple[tuple[tuple[tuple[float, float], ...], ...], ...]
    line_spacing_m: float = 0.0
    heading_deg: float | str | None = None
    swath_angle_deg: float | None = None
    overlap: float = 0.1
    lead_in_m: float = 0.0
    line_start: LineAction | None = None
    line_end: LineAction | None = None
    run_out_m: float = 0.0
    cross_spacing_m: float = 0.0
    perimeter: bool = False

    @property
    def polygon_latlon(self) -> tuple[tuple[float, float], ...]:
        """Every corner of the area's outer rings (what the model's box must hold)."""
        return tuple(p for rings in self.area_latlon for p in rings[0])


@dataclass(frozen=True)
class BoatSpec:
    """A ``[[boat]]`` table: one boat of a fleet, where it starts and its vessel (the spec's with its own keys)."""

    name: str
    lat_deg: float
    lon_deg: float
    vessel: VesselProfile
    #: Its SYSID_THISMAV, where the boats share one link (``usvmission bridge``).
    sysid: int | None = None


#: ``[fleet] separation_m`` when it is not given: no two boats nearer than this at one time.
DEFAULT_SEPARATION_M = 50.0
#: ``[fleet] slack_s`` when it is not given: how far one boat may run ahead of or behind another's time (starts given
#: by hand seconds apart, turns and wind) and still be kept ``separation_m`` from it.
DEFAULT_SLACK_S = 30.0
#: ``[fleet] track_error_m`` when it is not given: how far a boat may sail off its planned line (Rover held the
#: demo survey's lines on the SITL to within 3 m), so two boats are planned ``separation_m`` plus twice this apart.
DEFAULT_TRACK_ERROR_M = 3.0


@dataclass(frozen=True)
class MissionSpec:
    """A parsed mission spec."""

    name: str
    charts: tuple[Path, ...]
    vessel: VesselProfile
    hex_side: HexSide
    start: Point
    #: None: the mission ends where its last task or survey does (a spec with a ``[[survey]]`` may leave out
    #: ``[goal]``).
    goal: Point | None
    tasks: tuple[Point, ...]
    solver: str = "auto"
    seed: int = 0
    cost: str = "distance"
    bbox: tuple[float, float, float, float] | None = None
    mission: dict[str, Any] = field(default_factory=dict)
    source: Path | None = None
    areas: AreaPolicy = field(default_factory=AreaPolicy)
    start_from_vehicle: str | None = None
    surveys: tuple[SurveySpec, ...] = ()
    #: The mission starts where the first survey's first line does (a spec with a ``[[survey]]`` may leave out
    #: ``[start]``); ``start`` is then a placeholder without a position until the planner lays the survey.
    start_at_survey: bool = False
    #: ``[tide]``: a tide source (:func:`~usvmission.tide.source.read_tide`) and the departure (s since 1970 UTC):
    #: every charted depth then has the lowest water of the voyage added (:func:`~usvmission.routing.tidal.tide_vessel`).
    tide_file: Path | None = None
    depart_s: float | None = None
    #: ``[current]``: the water's motion (:mod:`usvmission.tide.current`): times are over the ground through it.
    current: Current | None = None
    #: ``[[boat]]``: a fleet sharing the tasks and survey lines (:mod:`usvmission.fleet`); ``start`` is the first's.
    boats: tuple[BoatSpec, ...] = ()
    #: ``[fleet] separation_m``: the nearest two boats may come at one time.
    separation_m: float = DEFAULT_SEPARATION_M
    #: ``[fleet] slack_s``: how far one boat may run off another's time and still be kept apart.
    slack_s: float = DEFAULT_SLACK_S
    #: ``[fleet] track_error_m``: how far a boat may sail off its planned line and still be kept apart.
    track_error_m: float = DEFAULT_TRACK_ERROR_M

    def from_position(self, lat: float, lon: float) -> MissionSpec:
        """The same spec starting at a position (the vehicle's, read by the CLI)."""
        return replace(self, start=replace(self.start, lat_deg=lat, lon_deg=lon))

    @property
    def start_known(self) -> bool:
        """Whether the start has a position (a ``from_vehicle`` start has none until the vehicle is read)."""
        return math.isfinite(self.start.lat_deg) and math.isfinite(self.start.lon_deg)

    @property
    def points(self) -> tuple[Point, ...]:
        """Start, tasks, goal (those given): the order of the cost matrix."""
        return ((*(() if self.start_at_survey else (self.start,)), *self.tasks,
                 *(() if self.goal is None else (self.goal,))))


class _Reader:
    """Checks one spec file's tables and values; every error names the file, the table and the key."""

    def __init__(self, src: Path) -> None:
        self.src = src

    def fail(self, where: str, text: str) -> SpecError:
        return SpecError(f"{self.src}: {where}{text}")

    def table(self, data: Any, name: str, known: tuple[str, ...], required: bool = False) -> dict[str, Any]:
        """A table, checked to hold only known keys (the nearest known key suggested for a typo)."""
        if data is None:
            if required:
                raise self.fail("", f"[{name}] is missing; it needs {' and '.join(k for k in known if k in ('lat', 'lon'))}")
            return {}
        if not isinstance(data, dict):
            raise self.fail("", f"[{name}] must be a table")
        for key in data:
            if key not in known:
                near = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
                hint = f" (did you mean `{near[0]}`?)" if near else f"; known keys: {', '.join(known)}"
                raise self.fail(f"[{name}] ", f"unknown key `{key}`{hint}")
        return data

    def number(self, table: dict[str, Any], name: str, key: str, default: float | None = None) -> float:
        value = table.get(key, default)
        if value is None:
            raise self.fail(f"[{name}] ", f"`{key}` is missing")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(f"[{name}] ", f"`{key}` must be a number, got {value!r}")
        if not math.isfinite(value):
            raise self.fail(f"[{name}] ", f"`{key}` must be finite, got {value!r}")
        return float(value)

    def point(self, data: Any, name: str, default_name: str, keys: tuple[str, ...] = _POINT_KEYS) -> Point:
        table = self.table(data, name, keys, required=True)
        if "from_vehicle" in table and "lat" not in table and "lon" not in table:
            return Point(str(table.get("name", default_name)), math.nan, math.nan, 0.0)
        lat, lon = self.number(table, name, "lat"), self.number(table, name, "lon")
        if abs(lat) > 90 or abs(lon) > 180:
            raise self.fail(f"[{name}] ", f"position ({lat}, {lon}) is not a latitude in -90..90 and a longitude in -180..180")
        dwell = self.number(table, name, "dwell_s", 0.0)
        if dwell < 0:
            raise self.fail(f"[{name}] ", f"`dwell_s` must be >= 0, got {dwell:g}")
        return Point(str(table.get("name", default_name)), lat, lon, dwell)

    def boat(self, data: Any, k: int, vessel: VesselProfile, vessel_keys: tuple[str, ...]) -> BoatSpec:
        """A ``[[boat]]`` table: name, lat, lon, sysid and any [vessel] key of its own."""
        table = self.table(data, f"boat {k + 1}", ("name", "lat", "lon", "sysid", *vessel_keys), required=True)
        name = str(table.get("name", f"boat {k + 1}"))
        where = f"boat {name!r}"
        at = self.point({key: table[key] for key in ("lat", "lon") if key in table}, where, name)
        sysid = table.get("sysid")
        if sysid is not None and (isinstance(sysid, bool) or not isinstance(sysid, int) or not 1 <= sysid <= 255):
            raise self.fail(f"[{where}] ", f"`sysid` must be a whole number in 1..255, got {sysid!r}")
        own: dict[str, Any] = {key: table[key] if key == "zoc" else self.number(table, where, key) for key in table
               if key in vessel_keys}
        try:
            boat_vessel = replace(vessel, **own)
        except ValueError as exc:
            raise self.fail(f"[{where}] ", str(exc)) from None
        return BoatSpec(name, at.lat_deg, at.lon_deg, boat_vessel, sysid)

    def fleet(self, data: Any, boats: tuple[BoatSpec, ...]) -> tuple[float, float, float]:
        """``[fleet]``: ``separation_m``, ``slack_s`` and ``track_error_m``; checked against the boats (names and
        sysids each their own)."""
        table = self.table(data, "fleet", ("separation_m", "slack_s", "track_error_m"))
        if table and not boats:
            raise self.fail("[fleet] ", "is for a fleet: give the boats as [[boat]] tables (name, lat, lon)")
        separation = self.number(table, "fleet", "separation_m", DEFAULT_SEPARATION_M)
        if separation < 0:
            raise self.fail("[fleet] ", f"`separation_m` must be >= 0, got {separation:g}")
        slack = self.number(table, "fleet", "slack_s", DEFAULT_SLACK_S)
        if not 0 <= slack <= 600:
            raise self.fail("[fleet] ", f"`slack_s` must be 0 to 600 s, got {slack:g}")
        off = self.number(table, "fleet", "track_error_m", DEFAULT_TRACK_ERROR_M)
        if not 0 <= off <= 100:
            raise self.fail("[fleet] ", f"`track_error_m` must be 0 to 100 m, got {off:g}")
        names = [b.name for b in boats]
        if len(set(names)) != len(names):
            raise self.fail("", f"boat names must be unique, got {names}")
        ids = [b.sysid for b in boats if b.sysid is not None]
        for sysid in sorted({i for i in ids if ids.count(i) > 1}):
            both = [b.name for b in boats if b.sysid == sysid]
            raise self.fail("", f"boats {' and '.join(repr(n) for n in both)} both have sysid {sysid}: each boat on "
                                "one link needs its own SYSID_THISMAV")
        return separation, slack, off

    def survey(self, data: Any, k: int) -> SurveySpec:
        """A ``[[survey]]`` table: its polygon (inline or an area file beside the spec) and its spacing."""
        table = self.table(data, f"survey {k + 1}", _SURVEY_KEYS, required=False)
        name = str(table.get("name", f"survey {k + 1}"))
        where = f"[survey {name!r}] "
        if ("polygon" in table) == ("area" in table):
            raise self.fail(where, "give `polygon = [[lat, lon], ...]` or `area = \"file\"` (one of them)")
        if "area" in table:
            from usvmission.errors import InputError
            from usvmission.mission.formats.area import read_area

            try:
                parts = read_area(self.src.parent / str(table["area"]), name)
            except InputError as exc:
                raise self.fail(where, str(exc)) from None
        else:
            raw = table["polygon"]
            if not isinstance(raw, list) or not all(isinstance(p, list) and len(p) == 2 for p in raw):
                raise self.fail(where, "`polygon` must be a list of [lat, lon] pairs")
            ring = [(self.number({"lat": p[0]}, f"survey {name!r}", "lat"), self.number({"lon": p[1]}, f"survey {name!r}", "lon"))
                    for p in raw]
            from usvmission.mission.formats.area import closed

            parts = [[closed(ring)]] if ring else [[ring]]  # corners as QGroundControl lists them are closed too
        heading = table.get("heading_deg", "auto")
        if isinstance(heading, str) and heading not in ("auto", "contour"):
            raise self.fail(where, f"`heading_deg` must be degrees true, \"auto\" or \"contour\", got {heading!r}")
        if heading not in ("auto", "contour"):
            heading = self.number(table, f"survey {name!r}", "heading_deg")
        swath = self.number(table, f"survey {name!r}", "swath_angle_deg") if "swath_angle_deg" in table else None
        spacing = self.number(table, f"survey {name!r}", "line_spacing_m") if "line_spacing_m" in table else 0.0
        overlap = self.number(table, f"survey {name!r}", "overlap", 0.1)
        lead = self.number(table, f"survey {name!r}", "lead_in_m", 0.0)
        run_out = self.number(table, f"survey {name!r}", "run_out_m", 0.0)
        cross = self.number(table, f"survey {name!r}", "cross_spacing_m", 0.0)
        perimeter = table.get("perimeter", False)
        if not isinstance(perimeter, bool):
            raise self.fail(where, f"`perimeter` must be true or false, got {perimeter!r}")
        from usvmission.routing.survey import SurveyParams

        try:
            SurveyParams(spacing, None, swath, overlap, lead, run_out, cross)
            actions = [parse_line_action(table[key]) if key in table else None for key in ("line_start", "line_end")]
        except ValueError as exc:
            raise self.fail(where, str(exc)) from None
        area = tuple(tuple(tuple(r) for r in rings) for rings in parts)
        return SurveySpec(name, area, spacing, heading if heading == "contour" else (None if heading == "auto" else float(heading)),
                          swath, overlap, lead, line_start=actions[0], line_end=actions[1], run_out_m=run_out,
                          cross_spacing_m=cross, perimeter=perimeter)


def load_spec(path: str | Path) -> MissionSpec:
    """
    Read a mission spec; paths in it are relative to the spec file.

    Raises
    ------
    SpecError
        The file is missing or not TOML, a table holds an unknown key (the nearest known one is suggested),
        or a value is missing or malformed; the message names the file, the table and the key.
    """
    from usvmission.mission.items import MissionParams

    src = Path(path)
    try:
        data = tomllib.loads(src.read_text(encoding="utf-8"))
    except OSError as exc:
        raise SpecError(f"cannot read spec {src}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise SpecError(f"{src} is not a text (UTF-8) file") from None
    except tomllib.TOMLDecodeError as exc:
        raise SpecError(f"{src} is not valid TOML: {exc}") from None
    r = _Reader(src)
    for key in data:
        if key not in _TOP_KEYS:
            near = difflib.get_close_matches(key, _TOP_KEYS, n=1, cutoff=0.6)
            hint = f" (did you mean `{near[0]}`?)" if near else f"; known keys: {', '.join(_TOP_KEYS)}"
            raise r.fail("", f"unknown key `{key}`{hint}")
    charts = data.get("charts")
    if not isinstance(charts, list) or not charts or not all(isinstance(c, str) for c in charts):
        raise r.fail("", "`charts` must be a non-empty list of chart files or folders")
    vessel_keys = tuple(f.name for f in fields(VesselProfile) if not f.name.startswith("tide"))  # tides: [tide]
    vt = r.table(data.get("vessel"), "vessel", vessel_keys)
    try:
        if "zoc" in vt and not isinstance(vt["zoc"], bool):
            raise r.fail("[vessel] ", f"`zoc` must be true or false, got {vt['zoc']!r}")
        values: dict[str, Any] = {k: vt[k] if k == "zoc" else r.number(vt, "vessel", k) for k in vt}
        vessel = VesselProfile(**values)
    except SpecError:
        raise
    except ValueError as exc:
        raise r.fail("[vessel] ", str(exc)) from None
    areas_table = data.get("areas", {})
    if not isinstance(areas_table, dict):
        raise r.fail("", "[areas] must be a table")
    try:
        areas = AreaPolicy.from_mapping(areas_table)
    except ValueError as exc:
        raise r.fail("[areas] ", str(exc)) from None
    grid = r.table(data.get("grid"), "grid", _GRID_KEYS)
    try:
        side = parse_hex_side(grid.get("hex_side", "50 m"))
    except ValueError as exc:
        raise r.fail("[grid] ", f"`hex_side`: {exc}") from None
    bbox = grid.get("bbox")
    if bbox is not None:
        if not isinstance(bbox, list) or len(bbox) != 4:
            raise r.fail("[grid] ", "`bbox` must be [W, S, E, N]")
        box = {"W": bbox[0], "S": bbox[1], "E": bbox[2], "N": bbox[3]}
        bbox = [r.number(box, "grid", k) for k in "WSEN"]
    tasks_raw = data.get("task", [])
    if not isinstance(tasks_raw, list):
        raise r.fail("", "tasks are given as [[task]] tables")
    tasks = tuple(r.point(t, f"task {k + 1}", str(k + 1)) for k, t in enumerate(tasks_raw))
    surveys_raw = data.get("survey", [])
    if not isinstance(surveys_raw, list):
        raise r.fail("", "survey areas are given as [[survey]] tables")
    surveys = tuple(r.survey(t, k) for k, t in enumerate(surveys_raw))
    tour = r.table(data.get("tour"), "tour", _TOUR_KEYS)
    solver = tour.get("solver", "auto")
    if solver not in ("auto", "exact", "aco"):
        raise r.fail("[tour] ", f"`solver` is {solver!r}; supported: auto, exact, aco")
    cost = tour.get("cost", "distance")
    if cost not in ("distance", "sailing"):
        raise r.fail("[tour] ", f"`cost` is {cost!r}; supported: distance, sailing")
    seed = tour.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise r.fail("[tour] ", f"`seed` must be a whole number >= 0, got {seed!r}")
    names = [t.name for t in tasks] + [sv.name for sv in surveys]
    if len(set(names)) != len(names):
        raise r.fail("", f"task and survey names must be unique, got {names}")
    from_vehicle = (data.get("start") or {}).get("from_vehicle") if isinstance(data.get("start"), dict) else None
    if from_vehicle is not None and not isinstance(from_vehicle, str):
        raise r.fail("[start] ", f"`from_vehicle` must be a connection string such as \"udpout:127.0.0.1:14550\", "
                                 f"got {from_vehicle!r}")
    boats_raw = data.get("boat", [])
    if not isinstance(boats_raw, list):
        raise r.fail("", "boats are given as [[boat]] tables")
    boats = tuple(r.boat(b, k, vessel, vessel_keys) for k, b in enumerate(boats_raw))
    separation, slack, off_track = r.fleet(data.get("fleet"), boats)
    if boats and (data.get("start") is not None or data.get("goal") is not None):
        raise r.fail("", "with [[boat]] tables each boat starts at its own lat, lon and ends where its last task or "
                         "line does: leave out [start] and [goal]")
    at_survey = bool(surveys) and data.get("start") is None and not boats  # it starts at the first line
    tide = r.table(data.get("tide"), "tide", ("file", "depart"))
    if tide and not ("file" in tide and "depart" in tide):
        raise r.fail("[tide] ", "needs both `file` (a tide station's JSON or a CSV of heights) and `depart` (ISO 8601 "
                                "with its zone, e.g. \"2026-12-21T14:30Z\")")
    depart_s = None
    if tide:
        from usvmission.errors import TideError
        from usvmission.tide.source import parse_time_s

        try:
            depart_s = parse_time_s(str(tide["depart"]), "`depart`")
        except TideError as exc:
            raise r.fail("[tide] ", str(exc)) from None
    current = _current(r, data.get("current"))
    mission = r.table(data.get("mission"), "mission", tuple(f.name for f in fields(MissionParams)))
    try:
        MissionParams(**mission)
    except (TypeError, ValueError) as exc:
        raise r.fail("[mission] ", str(exc)) from None
    return MissionSpec(
        name=str(data.get("name", src.stem)),
        charts=tuple(src.parent / str(c) for c in charts),
        vessel=vessel,
        hex_side=side,
        start=(Point(boats[0].name, boats[0].lat_deg, boats[0].lon_deg) if boats else
               Point("start", math.nan, math.nan) if at_survey else
               r.point(data.get("start"), "start", "start", _START_KEYS)),
        goal=None if boats or (surveys and data.get("goal") is None) else r.point(data.get("goal"), "goal", "goal"),
        start_at_survey=at_survey,
        tide_file=src.parent / str(tide["file"]) if tide else None,
        depart_s=depart_s,
        current=current,
        tasks=tasks,
        solver=solver,
        seed=seed,
        cost=cost,
        bbox=tuple(bbox) if bbox else None,
        mission=dict(mission),
        source=src,
        areas=areas,
        start_from_vehicle=from_vehicle,
        surveys=surveys,
        boats=boats,
        separation_m=separation,
        slack_s=slack,
        track_error_m=off_track,
    )


def _current(r: _Reader, data: Any) -> Current | None:
    """``[current]``: ``speed_mps`` and ``toward_deg`` (a constant current), or ``file`` (a CSV of points, or an
    ocean model's NetCDF)."""
    table = r.table(data, "current", ("speed_mps", "toward_deg", "file"))
    if not table:
        return None
    from usvmission.errors import TideError
    from usvmission.tide.current import constant_current, read_current

    if "file" in table:
        if len(table) > 1:
            raise r.fail("[current] ", "give `file`, or `speed_mps` and `toward_deg`, not both")
        try:
            return read_current(r.src.parent / str(table["file"]))
        except TideError as exc:
            raise r.fail("[current] ", str(exc)) from None
    speed, toward = r.number(table, "current", "speed_mps"), r.number(table, "current", "toward_deg")
    if speed < 0:
        raise r.fail("[current] ", f"`speed_mps` must be >= 0, got {speed:g}")
    return constant_current(speed, toward)
