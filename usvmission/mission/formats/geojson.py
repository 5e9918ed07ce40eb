"""
A mission as GeoJSON (items, fences and rally points, for QGIS and web maps), and routes read back from our own
GeoJSON: a mission's (its ``mission_item`` points by ``seq``) or a route's (``usvmission route -o``: its
``waypoint`` points by ``index``, else its ``route`` line).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from usvmission.errors import PlanFormatError
from usvmission.mission.fence_area import fence_rings
from usvmission.mission.items import Mission
from usvmission.mission.mavenums import MavCmd
from usvmission.mission.routepoints import RoutePoint


def mission_features(mission: Mission) -> list[dict[str, Any]]:
    """Point features for items and rally points, polygons for fences."""
    tasks = {seq: name for name, seq in mission.task_items.items()}
    feats: list[dict[str, Any]] = []
    for it in mission.items:
        if it.command != MavCmd.NAV_WAYPOINT:
            continue
        props: dict[str, Any] = {"kind": "mission_item", "seq": it.seq, "command": it.command.name,
                                 "hold_s": it.param1, "arrived_radius_m": it.param2}
        if it.seq in tasks:
            props["task"] = tasks[it.seq]
        if it.seq == 0 and mission.dialect == "ardupilot":
            props["kind"] = "home"
        feats.append({"type": "Feature", "properties": props,
                      "geometry": {"type": "Point", "coordinates": [it.lon_deg, it.lat_deg]}})
    for inclusion, ring in fence_rings(mission.fence):
        if len(ring) >= 3:
            coords = [[lon, lat] for lon, lat in ring]
            feats.append({"type": "Feature", "properties": {"kind": "fence", "inclusion": inclusion,
                                                             "vertices": len(ring)},
                          "geometry": {"type": "Polygon", "coordinates": [coords + [coords[0]]]}})
    for it in mission.rally:
        feats.append({"type": "Feature", "properties": {"kind": "rally", "seq": it.seq},
                      "geometry": {"type": "Point", "coordinates": [it.lon_deg, it.lat_deg]}})
    return [f for f in feats if all(math.isfinite(c) for c in _flat(f["geometry"]["coordinates"]))]


def _flat(c: Any) -> list[float]:
    if isinstance(c, (int, float)):
        return [float(c)]
    return [v for x in c for v in _flat(x)]


def read_geojson_route(path: str | Path) -> list[RoutePoint]:
    """
    The route in one of our GeoJSON files: a mission's items (home first, task names and holds kept), else a
    route's waypoints, else its route line.

    Raises
    ------
    PlanFormatError
        Not JSON, not a FeatureCollection, or no route in it.
    """
    try:
        doc = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PlanFormatError(str(path), "the file", type(exc).__name__, "a GeoJSON FeatureCollection") from None
    feats = doc.get("features") if isinstance(doc, dict) else None
    if not isinstance(feats, list):
        raise PlanFormatError(str(path), "features", doc if not isinstance(doc, dict) else doc.get("features"),
                              "a GeoJSON FeatureCollection")

    try:
        route = _route_of(feats)
    except (AttributeError, KeyError, IndexError, TypeError, ValueError):
        raise PlanFormatError(str(path), "a feature", "malformed",
                              "GeoJSON Features with properties and numeric coordinates") from None
    if route:
        return route
    raise PlanFormatError(str(path), "features", f"{len(feats)} features",
                          "usvmission's mission or route GeoJSON (mission_item or waypoint points, or a route line)")


def _route_of(feats: list[Any]) -> list[RoutePoint]:
    """The route in a list of features (module docstring's order), or [] when none is there."""
    def points(kind: str, key: str) -> list[tuple[float, dict[str, Any], list[float]]]:
        out = []
        for f in feats:
            props, geom = f.get("properties") or {}, f.get("geometry") or {}
            if props.get("kind") in (kind, "home") and geom.get("type") == "Point" and key in props:
                out.append((float(props[key]), props, geom["coordinates"]))
        return sorted(out, key=lambda t: t[0])

    items = points("mission_item", "seq")
    if len(items) >= 2:
        return [RoutePoint(float(c[1]), float(c[0]), str(p.get("task", "home" if p.get("kind") == "home" else "")),
                           float(p.get("hold_s", 0.0) or 0.0), float(p.get("arrived_radius_m", 0.0) or 0.0))
                for _, p, c in items]
    wps = points("waypoint", "index")
    if len(wps) >= 2:
        return [RoutePoint(float(c[1]), float(c[0])) for _, _, c in wps]
    for f in feats:
        props, geom = f.get("properties") or {}, f.get("geometry") or {}
        if props.get("kind") == "route" and geom.get("type") == "LineString" and len(geom.get("coordinates", [])) >= 2:
            return [RoutePoint(float(lat), float(lon)) for lon, lat, *_ in geom["coordinates"]]
    return []
