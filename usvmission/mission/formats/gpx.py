"""
GPX 1.1 routes and tracks (OpenCPN and most chart plotters), through gpxpy: the only gpxpy user.

Written: the mission as a ``<rte>`` (route points named after task points, ``<desc>`` with hold time and
arrived radius) and, optionally, the densified path as a ``<trk>``. Read: the first route, else the first
track, as route points.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

from usvmission.atomic import write_text
from usvmission.errors import PlanFormatError
from usvmission.mission.routepoints import RoutePoint

_DESC = re.compile(r"hold (?P<hold>[0-9.]+) s, arrived radius (?P<radius>[0-9.]+) m")


def dumps(points: Sequence[RoutePoint], name: str, track_latlon: Sequence[tuple[float, float]] = ()) -> str:
    """GPX 1.1 text of a route (and an optional track)."""
    import gpxpy.gpx

    doc = gpxpy.gpx.GPX()
    doc.creator = "usvmission"
    route = gpxpy.gpx.GPXRoute(name=name, description="usvmission route; not for navigation")
    for k, p in enumerate(points):
        route.points.append(gpxpy.gpx.GPXRoutePoint(
            latitude=p.lat_deg, longitude=p.lon_deg, name=p.name or f"WP{k}",
            description=f"hold {p.hold_s:g} s, arrived radius {p.arrived_radius_m:g} m"))
    doc.routes.append(route)
    if track_latlon:
        track = gpxpy.gpx.GPXTrack(name=f"{name} (path)")
        seg = gpxpy.gpx.GPXTrackSegment()
        seg.points.extend(gpxpy.gpx.GPXTrackPoint(latitude=lat, longitude=lon) for lat, lon in track_latlon)
        track.segments.append(seg)
        doc.tracks.append(track)
    return str(doc.to_xml(version="1.1"))


def write_gpx(points: Sequence[RoutePoint], path: str | Path, name: str,
              track_latlon: Sequence[tuple[float, float]] = ()) -> None:
    """Write a ``.gpx`` file atomically."""
    write_text(path, dumps(points, name, track_latlon))


def loads(text: str, path: str = "<string>") -> list[RoutePoint]:
    """
    The first route of a GPX document (else its first track) as route points.

    Raises
    ------
    PlanFormatError
        Not GPX, or no route or track with points.
    """
    import gpxpy
    import gpxpy.gpx

    try:
        doc = gpxpy.parse(text)
    except (gpxpy.gpx.GPXException, ValueError) as exc:
        raise PlanFormatError(path, "document", str(exc).splitlines()[0][:80] if str(exc) else "unreadable",
                              "GPX 1.0 or 1.1 XML") from None
    for route in doc.routes:
        if route.points:
            out = []
            for p in route.points:
                m = _DESC.search(p.description or p.comment or "")
                out.append(RoutePoint(p.latitude, p.longitude, p.name or "", float(m["hold"]) if m else 0.0,
                                      float(m["radius"]) if m else 0.0))
            return out
    for track in doc.tracks:
        pts = [p for seg in track.segments for p in seg.points]
        if pts:
            return [RoutePoint(p.latitude, p.longitude, p.name or "") for p in pts]
    raise PlanFormatError(path, "rte/trk", "none with points", "a <rte> or <trk> with points")


def read_gpx(path: str | Path) -> list[RoutePoint]:
    """Read a ``.gpx`` file's route (or track)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise PlanFormatError(str(path), "file", exc.strerror or "unreadable", "a readable GPX file") from None
    except UnicodeDecodeError:
        raise PlanFormatError(str(path), "file", "not UTF-8 text", "a GPX (XML) file") from None
    return loads(text, str(path))
