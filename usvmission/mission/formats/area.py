"""Survey area files: the polygons of a GeoJSON, KML or GPX file, with their holes, as (lat, lon) rings."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from usvmission.errors import InputError

#: One polygon of an area: its outer ring first, then its holes; each ring (lat, lon) points, closed.
Rings = list[list[tuple[float, float]]]


def read_area(path: Path, name: str, kind: str = "survey") -> list[Rings]:
    """
    Every polygon of an area file, each with its holes, as (lat, lon) rings, closed: GeoJSON (every Polygon and
    MultiPolygon part, of the geometry or of every feature, inner rings as holes), KML (every ``<Polygon>``,
    ``innerBoundaryIs`` as holes) or GPX (every route, else every track, each its own polygon, closed if it is not).

    Raises
    ------
    InputError
        The file is missing, unreadable or holds no polygon.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{kind} {name!r}: cannot read {path}: {exc.strerror or exc}") from None
    suffix = path.suffix.lower()
    try:
        if suffix in (".geojson", ".json"):
            parts = _geojson_parts(json.loads(text))
        elif suffix == ".kml":
            parts = _kml_parts(ET.fromstring(text))
        elif suffix == ".gpx":
            parts = _gpx_parts(ET.fromstring(text))
        else:
            raise InputError(f"{kind} {name!r}: {path}: an area file is .geojson, .kml or .gpx")
    except (ValueError, ET.ParseError, KeyError, TypeError, IndexError, AttributeError) as exc:
        raise InputError(f"{kind} {name!r}: {path} is not a readable {suffix[1:]} file ({exc})") from None
    parts = [[closed(r) for r in rings if len(r) >= 3] for rings in parts]
    parts = [rings for rings in parts if rings]
    if not parts:
        raise InputError(f"{kind} {name!r}: {path} holds no polygon")
    return parts


def closed(ring: list[tuple[float, float]]) -> list[tuple[float, float]]:
    """The ring with its first point repeated at its end (corners as QGroundControl lists them are closed)."""
    return ring if ring and ring[0] == ring[-1] else [*ring, ring[0]]


def _lonlat_ring(coords: Any) -> list[tuple[float, float]]:
    return [(float(lat), float(lon)) for lon, lat, *_ in coords]


def _geojson_parts(data: Any) -> list[Rings]:
    if data.get("type") == "FeatureCollection":
        geoms = [f.get("geometry") or {} for f in data.get("features") or []]
    elif data.get("type") == "Feature":
        geoms = [data.get("geometry") or {}]
    elif data.get("type") == "GeometryCollection":
        geoms = list(data.get("geometries") or [])
    else:
        geoms = [data]
    out: list[Rings] = []
    for g in geoms:
        if g.get("type") == "Polygon":
            out.append([_lonlat_ring(r) for r in g["coordinates"]])
        elif g.get("type") == "MultiPolygon":
            out += [[_lonlat_ring(r) for r in poly] for poly in g["coordinates"]]
    return out


def _kml_coords(el: ET.Element) -> list[tuple[float, float]]:
    for c in el.iter():
        if c.tag.endswith("coordinates") and c.text:
            pts = [p.split(",") for p in c.text.split()]
            return [(float(p[1]), float(p[0])) for p in pts]
    return []


def _kml_parts(root: ET.Element) -> list[Rings]:
    out: list[Rings] = []
    for el in root.iter():
        if not el.tag.endswith("Polygon"):
            continue
        outer = [_kml_coords(b) for b in el if b.tag.endswith("outerBoundaryIs")]
        inner = [_kml_coords(b) for b in el if b.tag.endswith("innerBoundaryIs")]
        if outer and outer[0]:
            out.append([outer[0], *[r for r in inner if r]])
    return out


def _gpx_parts(root: ET.Element) -> list[Rings]:
    for group, point in (("rte", "rtept"), ("trk", "trkpt")):
        rings = [[(float(p.attrib["lat"]), float(p.attrib["lon"])) for p in el.iter() if p.tag.endswith(point)]
                 for el in root.iter() if el.tag.split("}")[-1] == group]
        rings = [r for r in rings if len(r) >= 3]
        if rings:
            return [[r] for r in rings]
    return []
