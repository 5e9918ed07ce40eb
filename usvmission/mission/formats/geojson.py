"""A mission as GeoJSON: items, fences and rally points, for QGIS and web maps."""

from __future__ import annotations

import math
from typing import Any

from usvmission.mission.fence_area import fence_rings
from usvmission.mission.items import Mission
from usvmission.mission.mavenums import MavCmd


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
