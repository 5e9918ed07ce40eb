"""
What a route check treats as unsafe: the chart rules beyond depth (enc-safety.md).

Each charted feature that matters is turned into a :class:`Feature` with the rule
that makes it matter:

* ``danger`` - rocks, wrecks and obstructions with no ``VALSOU`` or one shallower
  than the required depth, and land charted as points or lines;
* ``shoal sounding`` - a ``SOUNDG`` shallower than the required depth;
* ``structure`` - piers, pontoons, hulks, docks, gates, dams, dykes, mooring
  facilities, piles, platforms, pylons, cranes and fixed beacons, whatever
  their geometry (a mooring buoy, ``MORFAC`` ``CATMOR`` 7, is a floating mark);
* ``overhead clearance`` - bridges, overhead cables and pipes and conveyors
  whose charted clearance is below air draft plus margin, or not charted;
* ``floating mark`` - buoys, kept clear by the smaller buoy clearance.

Areas with special conditions become :class:`AreaFeature` values with the action
an :class:`AreaPolicy` gives them (closed, avoided at a cost, passed with
caution at a smaller cost, or allowed and only reported); traffic-lane parts
(``TSSLPT`` with ``ORIENT``) become :class:`Lane` values. Everything here is in
lon/lat; :mod:`usvmission.charts.navigable` projects it.
"""

from __future__ import annotations

import datetime as dt
import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Literal

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.charts.chart import (
    FLOATING_CLASSES,
    OVERHEAD_CLASSES,
    STRUCTURE_CLASSES,
    Chart,
    ChartLayer,
)
from usvmission.vessel import VesselProfile

Action = Literal["closed", "avoid", "caution", "allow"]
ACTIONS: tuple[Action, ...] = ("closed", "avoid", "caution", "allow")
#: Penalty level of each action in the environment model (0 none; closed areas are not navigable at all).
ACTION_LEVEL: Mapping[str, int] = {"allow": 0, "caution": 1, "avoid": 2, "closed": 3}
DANGER_CLASSES = ("UWTROC", "WRECKS", "OBSTRN")
#: Bridge categories that open (S-57 CATBRG 2-6 and 8).
OPENING_BRIDGES = {"2", "3", "4", "5", "6", "8"}
#: Survey quality (CATZOC): (depth uncertainty fixed part m, proportional part, position accuracy m).
#: D and U (unassessed) have no published figures; they are taken as twice category C.
ZOC_ACCURACY: Mapping[int, tuple[float, float, float]] = {
    1: (0.5, 0.01, 5.0), 2: (1.0, 0.02, 20.0), 3: (1.0, 0.02, 50.0),
    4: (2.0, 0.05, 500.0), 5: (4.0, 0.10, 1000.0), 6: (4.0, 0.10, 1000.0),
}
ZOC_NAMES: Mapping[int, str] = {1: "A1", 2: "A2", 3: "B", 4: "C", 5: "D", 6: "U"}
RESTRN_NAMES: Mapping[str, str] = {
    "7": "entry prohibited", "8": "entry restricted", "14": "area to be avoided", "13": "no wake",
    "1": "anchoring prohibited", "2": "anchoring restricted", "3": "fishing prohibited", "27": "speed restricted",
}


@dataclass(frozen=True)
class AreaPolicy:
    """
    What to do in each kind of area with special conditions.

    Each field is one of ``"closed"`` (not navigable), ``"avoid"`` (cell weights times
    ``avoid_factor``), ``"caution"`` (times ``caution_factor``) or ``"allow"`` (reported only).

    Parameters
    ----------
    entry_prohibited
        ``RESTRN`` 7 on any area.
    area_to_be_avoided
        ``RESTRN`` 14.
    separation_zone
        Traffic separation zones (``TSEZNE``).
    unsurveyed
        Unsurveyed areas (``UNSARE``).
    entry_restricted
        ``RESTRN`` 8.
    military
        Military practice areas (``MIPARE``) and military restricted areas (``CATREA`` 9).
    safety_zone
        Safety and security zones (``RESARE`` ``CATREA`` 1).
    caution
        Caution areas (``CTNARE``).
    fishing
        Fishing facilities and fish traps (``FSHFAC``).
    marine_farm
        Marine farms (``MARCUL``).
    log_pond
        Log ponds (``LOGPON``).
    other_restricted
        Any other restricted area (``RESARE``).
    avoid_factor, caution_factor
        Weight multipliers of "avoid" and "caution".
    """

    entry_prohibited: Action = "closed"
    area_to_be_avoided: Action = "closed"
    separation_zone: Action = "closed"
    unsurveyed: Action = "closed"
    entry_restricted: Action = "avoid"
    military: Action = "avoid"
    safety_zone: Action = "avoid"
    caution: Action = "caution"
    fishing: Action = "caution"
    marine_farm: Action = "caution"
    log_pond: Action = "caution"
    other_restricted: Action = "allow"
    avoid_factor: float = 10.0
    caution_factor: float = 2.0

    def __post_init__(self) -> None:
        for name in self.kinds():
            if getattr(self, name) not in ACTIONS:
                raise ValueError(f"area policy {name} must be one of {', '.join(ACTIONS)}, got {getattr(self, name)!r}")
        for name in ("avoid_factor", "caution_factor"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 1.0):
                raise ValueError(f"area policy {name} must be a number >= 1, got {value}")

    @classmethod
    def kinds(cls) -> tuple[str, ...]:
        """The names of the area kinds (the policy's action fields)."""
        return tuple(f.name for f in fields(cls) if not f.name.endswith("_factor"))

    @classmethod
    def from_mapping(cls, values: Mapping[str, object]) -> AreaPolicy:
        """
        A policy from a spec's ``[areas]`` table or CLI ``KIND=ACTION`` pairs.

        Raises
        ------
        ValueError
            An unknown key (the nearest known one suggested) or a bad action or factor.
        """
        known = {f.name for f in fields(cls)}
        for key in values:
            if key not in known:
                import difflib

                near = difflib.get_close_matches(key, sorted(known), n=1)
                hint = f" (did you mean {near[0]!r}?)" if near else ""
                raise ValueError(f"unknown area policy key `{key}`{hint}; known: {', '.join(sorted(known))}")
        for key, value in values.items():
            if key.endswith("_factor") and (isinstance(value, bool) or not isinstance(value, (int, float))):
                raise ValueError(f"area policy {key} must be a number, got {value!r}")
        return replace(cls(), **{k: float(v) if k.endswith("_factor") else v for k, v in values.items()})  # type: ignore[arg-type]

    def factor(self, level: int) -> float:
        """Weight multiplier of a penalty level."""
        return {0: 1.0, 1: self.caution_factor, 2: self.avoid_factor}.get(level, math.inf)


@dataclass(frozen=True)
class Feature:
    """A charted feature that a route must keep clear of, with the rule that says so."""

    object_class: str
    rule: str
    geometry: shapely.Geometry
    name: str = ""
    attributes: Mapping[str, str | float] = field(default_factory=dict)

    def describe(self) -> str:
        """One phrase: class, name and key attributes."""
        extra = ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in self.attributes.items())
        label = f"{self.object_class} {self.name!r}" if self.name else self.object_class
        return f"{label} ({self.rule}{'; ' + extra if extra else ''})"


@dataclass(frozen=True)
class AreaFeature:
    """An area with special conditions and the action the policy gives it."""

    object_class: str
    kind: str
    action: Action
    geometry: shapely.Geometry
    name: str = ""
    restrn: str = ""
    catrea: str = ""
    inform: str = ""

    def describe(self) -> str:
        """One phrase: class, name, restriction."""
        restr = ", ".join(RESTRN_NAMES.get(r, f"RESTRN {r}") for r in self.restrn.split(",") if r)
        label = f"{self.object_class} {self.name!r}" if self.name else self.object_class
        kind = self.kind.replace('_', ' ')
        parts = dict.fromkeys([kind, *([restr] if restr else []), self.action])  # each said once, in order
        return f"{label} ({'; '.join(parts)})"


@dataclass(frozen=True)
class Lane:
    """A traffic-lane part: traffic runs toward ``orient_deg`` (degrees true)."""

    orient_deg: float
    geometry: shapely.Geometry
    name: str = ""

    def against_m(self, leg_xy: npt.NDArray[np.float64]) -> tuple[float, shapely.Geometry]:
        """Metres of the straight leg ``[(x1, y1), (x2, y2)]`` (a plane with y north) inside the lane while
        heading more than 90 degrees off its direction, and that stretch."""
        (x1, y1), (x2, y2) = leg_xy
        course = math.degrees(math.atan2(x2 - x1, y2 - y1)) % 360
        if abs((course - self.orient_deg + 180) % 360 - 180) <= 90:
            return 0.0, shapely.LineString()
        inside = shapely.intersection(shapely.LineString(leg_xy), self.geometry)
        return float(shapely.length(inside)), inside


def _active(layer: ChartLayer, when: dt.date) -> np.ndarray:
    """Features in force on ``when``: full DATSTA/DATEND dates (CCYYMMDD) respected where present."""
    today = when.strftime("%Y%m%d")
    start = layer.text_attribute("DATSTA")
    end = layer.text_attribute("DATEND")
    out = np.ones(len(layer), dtype=bool)
    for k in range(len(layer)):
        s, e = str(start[k]), str(end[k])
        if len(s) == 8 and s.isdigit() and s > today:
            out[k] = False
        if len(e) == 8 and e.isdigit() and e < today:
            out[k] = False
    return out


def _features(layer: ChartLayer, rule: str, keep: np.ndarray, attrs: tuple[str, ...] = ()) -> Iterator[Feature]:
    names = layer.text_attribute("OBJNAM")
    for k in np.flatnonzero(keep):
        values: dict[str, str | float] = {}
        for a in attrs:
            v = layer.attributes.get(a)
            if v is not None and not np.isnan(v[k]):
                values[a] = float(v[k])
            elif a in layer.text and layer.text[a][k]:
                values[a] = str(layer.text[a][k])
        yield Feature(layer.object_class, rule, layer.geometries[k], str(names[k]), values)


def overhead_clearance(layer: ChartLayer) -> np.ndarray:
    """The clearance that counts per feature: closed clearance for opening bridges, safe clearance for cables."""
    verclr = layer.attribute("VERCLR")
    out = verclr.copy()
    if layer.object_class == "BRIDGE":
        verccl = layer.attribute("VERCCL")
        cat = layer.text_attribute("CATBRG")
        opening = np.array([bool(set(str(c).split(",")) & OPENING_BRIDGES) for c in cat], dtype=bool)
        use = opening & ~np.isnan(verccl)
        out[use] = verccl[use]
        out[~opening & np.isnan(out)] = verccl[~opening & np.isnan(out)]
    if layer.object_class == "CBLOHD":
        vercsa = layer.attribute("VERCSA")
        out = np.where(np.isnan(vercsa), out, vercsa)
    return out


def obstacles(chart: Chart, vessel: VesselProfile, when: dt.date | None = None) -> list[Feature]:
    """Every charted feature the vessel must keep clear of by the hazard clearance."""
    when = when or dt.date.today()
    need = vessel.required_depth_m
    out: list[Feature] = []
    for name in DANGER_CLASSES:
        layer = chart.layer(name)
        valsou = layer.attribute("VALSOU")
        out.extend(_features(layer, "danger", np.isnan(valsou) | (valsou < need), ("VALSOU", "WATLEV")))
    land = chart.layer("LNDARE")
    out.extend(_features(land, "land", shapely.get_dimensions(land.geometries) < 2))
    sound = chart.layer("SOUNDG")
    depth = sound.attribute("DEPTH")
    out.extend(_features(sound, "shoal sounding", depth < need, ("DEPTH",)))
    for name in STRUCTURE_CLASSES:
        layer = chart.layer(name)
        keep = _active(layer, when)
        if name == "MORFAC":
            keep &= layer.attribute("CATMOR") != 7
        out.extend(_features(layer, "structure", keep, ("CATSLC", "WATLEV", "CATMOR")))
    limit = vessel.required_clearance_m
    for name in OVERHEAD_CLASSES:
        layer = chart.layer(name)
        clearance = overhead_clearance(layer)
        low = (np.isnan(clearance) | (clearance < limit)) & _active(layer, when)
        for f, c in zip(_features(layer, "overhead clearance", low, ("VERCLR", "VERCCL", "VERCSA", "CATBRG")),
                        clearance[low]):
            attrs = dict(f.attributes)
            attrs["clearance"] = "not charted" if np.isnan(c) else float(c)
            out.append(replace(f, attributes=attrs))
    return out


def floating_marks(chart: Chart, when: dt.date | None = None) -> list[Feature]:
    """Buoys (and mooring buoys), kept clear by the buoy clearance."""
    when = when or dt.date.today()
    out: list[Feature] = []
    for name in FLOATING_CLASSES:
        layer = chart.layer(name)
        out.extend(_features(layer, "floating mark", _active(layer, when)))
    morfac = chart.layer("MORFAC")
    out.extend(_features(morfac, "floating mark", (morfac.attribute("CATMOR") == 7) & _active(morfac, when)))
    return out


def _area_kinds(object_class: str, restrn: set[str], catrea: set[str]) -> list[str]:
    kinds = []
    if "7" in restrn:
        kinds.append("entry_prohibited")
    if "14" in restrn:
        kinds.append("area_to_be_avoided")
    if "8" in restrn:
        kinds.append("entry_restricted")
    by_class = {"MIPARE": "military", "CTNARE": "caution", "FSHFAC": "fishing", "MARCUL": "marine_farm",
                "LOGPON": "log_pond", "TSEZNE": "separation_zone", "UNSARE": "unsurveyed"}
    if object_class in by_class:
        kinds.append(by_class[object_class])
    if object_class == "RESARE":
        if "9" in catrea:
            kinds.append("military")
        if "1" in catrea:
            kinds.append("safety_zone")
        if not kinds:
            kinds.append("other_restricted")
    return kinds


def special_areas(chart: Chart, policy: AreaPolicy, when: dt.date | None = None) -> list[AreaFeature]:
    """Areas with special conditions in force, each with the strictest action of its kinds."""
    when = when or dt.date.today()
    out: list[AreaFeature] = []
    for name in ("RESARE", "MIPARE", "CTNARE", "FSHFAC", "MARCUL", "LOGPON", "TSEZNE", "UNSARE"):
        layer = chart.layer(name).of_dimension(2)
        if not len(layer):
            continue
        active = _active(layer, when)
        restrn, catrea = layer.text_attribute("RESTRN"), layer.text_attribute("CATREA")
        names, inform = layer.text_attribute("OBJNAM"), layer.text_attribute("INFORM")
        for k in np.flatnonzero(active):
            r = {x for x in str(restrn[k]).split(",") if x}
            c = {x for x in str(catrea[k]).split(",") if x}
            kinds = _area_kinds(name, r, c)
            actions = [(ACTION_LEVEL[getattr(policy, kd)], kd) for kd in kinds]
            level, kind = max(actions)
            action: Action = getattr(policy, kind)
            out.append(AreaFeature(name, kind, action, layer.geometries[k], str(names[k]),
                                   str(restrn[k]), str(catrea[k]), str(inform[k])))
    return out


def traffic_lanes(chart: Chart, when: dt.date | None = None) -> list[Lane]:
    """Traffic-lane parts with a charted direction."""
    when = when or dt.date.today()
    layer = chart.layer("TSSLPT").of_dimension(2)
    orient = layer.attribute("ORIENT")
    keep = ~np.isnan(orient) & _active(layer, when)
    names = layer.text_attribute("OBJNAM")
    inform = layer.text_attribute("INFORM")
    return [Lane(float(orient[k]) % 360.0, layer.geometries[k], str(names[k]) or str(inform[k]))
            for k in np.flatnonzero(keep)]


def zoc_zones(chart: Chart) -> list[tuple[int, shapely.Geometry]]:
    """Zones of confidence: (CATZOC, polygon), unassessed (6) where M_QUAL gives none."""
    layer = chart.layer("M_QUAL").of_dimension(2)
    cat = layer.attribute("CATZOC")
    return [(int(6 if np.isnan(c) else c), g) for c, g in zip(cat, layer.geometries)]
