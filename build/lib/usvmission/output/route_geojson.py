"""A route as GeoJSON: the smoothed line, waypoints with turn data, raw and visited cells."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from usvmission.atomic import write_text

if TYPE_CHECKING:
    from usvmission.grid.model import Model
    from usvmission.routing.route import Route


def route_features(model: Model, route: Route, leg: int | None = None) -> list[dict[str, Any]]:
    """GeoJSON features of one route: line, waypoints (with turns) and the raw cell path."""
    props: dict[str, Any] = {"from": route.start_name, "to": route.goal_name, **route.metrics.as_dict()}
    if leg is not None:
        props["leg"] = leg
    feats: list[dict[str, Any]] = [{
        "type": "Feature", "properties": {"kind": "route", **props},
        "geometry": {"type": "LineString", "coordinates": np.round(route.lonlat, 8).tolist()},
    }]
    turns = {t.waypoint_index: t.as_dict() for t in route.turns}
    for k, (lon, lat) in enumerate(route.lonlat):
        p: dict[str, Any] = {"kind": "waypoint", "index": k, "from": route.start_name, "to": route.goal_name}
        if k in turns:
            p["turn"] = turns[k]
        feats.append({"type": "Feature", "properties": p,
                      "geometry": {"type": "Point", "coordinates": [round(float(lon), 8), round(float(lat), 8)]}})
    rlon, rlat = model.frame.to_lonlat(route.raw_xy[:, 0], route.raw_xy[:, 1])
    feats.append({
        "type": "Feature", "properties": {"kind": "raw_path", "cells": len(route.raw_xy)},
        "geometry": {"type": "LineString", "coordinates": np.round(np.column_stack([rlon, rlat]), 8).tolist()},
    })
    return feats


def write_route_geojson(model: Model, route: Route, path: str | Path) -> None:
    """Write one route as a GeoJSON FeatureCollection (atomically)."""
    data = {"type": "FeatureCollection", "features": route_features(model, route)}
    write_text(path, json.dumps(data, indent=1))
