"""A flown track as GeoJSON."""

from __future__ import annotations

from typing import Any


def track_geojson(track: list[tuple[float, float, float]]) -> dict[str, Any]:
    """A track as a GeoJSON LineString with times."""
    return {"type": "FeatureCollection", "features": [{
        "type": "Feature", "properties": {"kind": "track", "time_s": [t for t, _, _ in track]},
        "geometry": {"type": "LineString", "coordinates": [[lon, lat] for _, lat, lon in track]},
    }]}
