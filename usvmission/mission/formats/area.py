"""Survey area files: the polygon of a GeoJSON, KML or GPX file, as (lat, lon) points."""

from __future__ import annotations

import json
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from usvmission.errors import InputError


def read_area(path: Path, name: str) -> list[tuple[float, float]]:
    """
    The polygon of an area file as (lat, lon) points, closed: GeoJSON (a Polygon, or the first Polygon feature),
    KML (the first ``<Polygon>``'s outer ring) or GPX (the first route or track, closed if it is not).

    Raises
    ------
    InputError
        The file is missing, unreadable or holds no polygon.
    """
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"survey {name!r}: cannot read {path}: {exc.strerror or exc}") from None
    suffix = path.suffix.lower()
    try:
        if suffix in (".geojson", ".json"):
            ring = _geojson_ring(json.loads(text))
        elif suffix == ".kml":
            ring = _kml_ring(ET.fromstring(text))
        elif suffix == ".gpx":
            ring = _gpx_ring(ET.fromstring(text))
        else:
            raise InputError(f"survey {name!r}: {path}: an area file is .geojson, .kml or .gpx")
    except (ValueError, ET.ParseError, KeyError, TypeError, IndexError) as exc:
        raise InputError(f"survey {name!r}: {path} is not a readable {suffix[1:]} file ({exc})") from None
    if not ring:
        raise InputError(f"survey {name!r}: {path} holds no polygon")
    return ring


def _geojson_ring(data: Any) -> list[tuple[float, float]]:
    geoms = [data] if data.get("type") in ("Polygon", "MultiPolygon") else [
        f.get("geometry") or {} for f in (data.get("features") or [data] if data.get("type") != "Feature" else [data])]
    for g in geoms:
        if g.get("type") == "Polygon":
            return [(float(lat), float(lon)) for lon, lat, *_ in g["coordinates"][0]]
        if g.get("type") == "MultiPolygon":
            return [(float(lat), float(lon)) for lon, lat, *_ in g["coordinates"][0][0]]
    return []


def _kml_ring(root: ET.Element) -> list[tuple[float, float]]:
    for el in root.iter():
        if el.tag.endswith("Polygon"):
            for c in el.iter():
                if c.tag.endswith("coordinates") and c.text:
                    pts = [p.split(",") for p in c.text.split()]
                    return [(float(p[1]), float(p[0])) for p in pts]
    return []


def _gpx_ring(root: ET.Element) -> list[tuple[float, float]]:
    for tag in ("rtept", "trkpt"):
        pts = [(float(el.attrib["lat"]), float(el.attrib["lon"])) for el in root.iter() if el.tag.endswith(tag)]
        if len(pts) >= 3:
            return pts if pts[0] == pts[-1] else [*pts, pts[0]]
    return []
