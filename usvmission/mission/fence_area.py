"""
The area a fence held by a vehicle lets it go: its polygons from the fence items, and a test of a position.

ArduPilot's rule (AC_Fence polygon fences): inside every inclusion polygon and outside every exclusion polygon and
exclusion circle. Measured in a local equirectangular plane about the fence (metres, fine over a harbour).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import shapely

from usvmission.mission.items import MissionItem
from usvmission.mission.mavenums import MavCmd

#: (lat, lon) -> (inside the allowed area, metres to its nearest edge).
FenceTest = Callable[[float, float], tuple[bool, float]]
_EARTH_M = 6_371_000.0


def fence_rings(items: Sequence[MissionItem]) -> list[tuple[bool, list[tuple[float, float]]]]:
    """Each fence polygon as ``(inclusion, [(lon, lat), ...])``, in item order (param1 is the vertex count)."""
    out: list[tuple[bool, list[tuple[float, float]]]] = []
    k = 0
    while k < len(items):
        it = items[k]
        if it.command in (MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION, MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION):
            n = max(int(it.param1), 1)
            out.append((it.command == MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                        [(v.lon_deg, v.lat_deg) for v in items[k : k + n]]))
            k += n
        else:
            k += 1
    return out


def fence_test(items: Sequence[MissionItem]) -> FenceTest | None:
    """Where the fence lets the boat go, or None for a fence with no polygon or circle."""
    rings = [(inc, ring) for inc, ring in fence_rings(items) if len(ring) >= 3]
    circles = [it for it in items if it.command == MavCmd.NAV_FENCE_CIRCLE_EXCLUSION]
    if not rings and not circles:
        return None
    lat0 = (rings[0][1][0][1] if rings else circles[0].lat_deg)
    lon0 = (rings[0][1][0][0] if rings else circles[0].lon_deg)
    kx = math.radians(1.0) * _EARTH_M * math.cos(math.radians(lat0))
    ky = math.radians(1.0) * _EARTH_M

    def xy(lon: float, lat: float) -> tuple[float, float]:
        return (lon - lon0) * kx, (lat - lat0) * ky

    inclusions = [shapely.Polygon([xy(*v) for v in ring]) for inc, ring in rings if inc]
    exclusions = [shapely.Polygon([xy(*v) for v in ring]) for inc, ring in rings if not inc]
    exclusions += [shapely.Point(*xy(c.lon_deg, c.lat_deg)).buffer(float(c.param1)) for c in circles]
    allowed = shapely.intersection_all(inclusions) if inclusions else None
    blocked = shapely.union_all(exclusions) if exclusions else shapely.Polygon()
    area = shapely.difference(allowed, blocked) if allowed is not None else None
    edge = shapely.boundary(area) if area is not None else shapely.boundary(blocked)
    shapely.prepare(edge)

    def test(lat: float, lon: float) -> tuple[bool, float]:
        p = shapely.Point(*xy(lon, lat))
        inside = bool(shapely.covers(area, p)) if area is not None else not bool(shapely.covers(blocked, p))
        return inside, float(shapely.distance(edge, p))

    return test
