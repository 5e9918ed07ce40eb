"""
What a route passes through: areas with special conditions and zones of confidence.

``passage(model, xy)`` follows a polyline in the model's plane over the
:class:`~usvmission.charts.navigable.NavigableArea` and reports, in metres
along the route, each area with special conditions it runs inside (class,
name, ``RESTRN``, the policy's action) and each zone of confidence it crosses,
with a warning wherever the zone's position accuracy is coarser than the
hazard clearance kept.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.charts.rules import ZOC_ACCURACY, ZOC_NAMES
from usvmission.geo import geodesic_length_m
from usvmission.grid.model import Model
from usvmission.routing.route import RouteTurn, unsafe_turns

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class AreaPassed:
    """An area with special conditions the route runs inside."""

    object_class: str
    name: str
    kind: str
    action: str
    restrn: str
    inside_m: float
    text: str

    def as_dict(self) -> dict[str, object]:
        """JSON-ready summary."""
        return {"class": self.object_class, "name": self.name, "kind": self.kind, "action": self.action,
                "RESTRN": self.restrn, "inside_m": round(self.inside_m, 1), "description": self.text}


@dataclass(frozen=True)
class Passage:
    """Areas passed, metres per zone of confidence, and warnings."""

    areas: tuple[AreaPassed, ...]
    zoc_m: dict[str, float]
    warnings: tuple[str, ...]

    def as_dict(self) -> dict[str, object]:
        """JSON-ready summary."""
        return {"areas": [a.as_dict() for a in self.areas],
                "zones_of_confidence_m": {k: round(v, 1) for k, v in self.zoc_m.items()},
                "warnings": list(self.warnings)}


def _length_m(model: Model, geom: shapely.Geometry) -> float:
    """Geodesic length of the line parts of a plane geometry."""
    total = 0.0
    for part in shapely.get_parts(geom):
        if shapely.get_dimensions(part) != 1:
            continue
        xy = shapely.get_coordinates(part)
        lon, lat = model.frame.to_lonlat(xy[:, 0], xy[:, 1])
        total += geodesic_length_m(lon, lat)
    return total


def passage(model: Model, xy: FloatArray, turns: tuple[RouteTurn, ...] = ()) -> Passage:
    """The areas and zones of confidence a polyline (in the model's plane) passes; warnings for unsafe turns too."""
    if len(xy) < 2:
        return Passage((), {}, ())
    line = shapely.LineString(xy)
    area = model.area
    passed = []
    for a in area.areas:
        if not shapely.intersects(a.geometry, line):
            continue
        inside = _length_m(model, shapely.intersection(line, a.geometry))
        if inside > 0:
            passed.append(AreaPassed(a.object_class, a.name, a.kind, a.action, a.restrn, inside, a.describe()))
    zoc: dict[str, float] = {}
    for category, geom in area.zones:
        if shapely.intersects(geom, line):
            metres = _length_m(model, shapely.intersection(line, geom))
            if metres > 0:
                key = ZOC_NAMES.get(category, str(category))
                zoc[key] = zoc.get(key, 0.0) + metres
    warnings = []
    clearance = model.vessel.hazard_clearance_m
    for category, name in ZOC_NAMES.items():
        metres = zoc.get(name, 0.0)
        accuracy = ZOC_ACCURACY[category][2]
        if metres > 0 and accuracy > clearance:
            warnings.append(f"{metres:.0f} m of the route lie in zone of confidence {name} (positions +-{accuracy:g} m), "
                            f"coarser than the {clearance:g} m clearance kept")
    for found in passed:
        if found.action in ("avoid", "caution", "closed"):
            warnings.append(f"runs {found.inside_m:.0f} m inside {found.text}")
    warnings.extend(unsafe_turns(turns, model.vessel.min_turn_radius_m))
    return Passage(tuple(passed), dict(sorted(zoc.items())), tuple(warnings))
