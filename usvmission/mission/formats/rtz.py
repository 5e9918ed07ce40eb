"""
RTZ, the IEC 61174 route exchange format ECDIS read and write, through lxml: the only lxml user.

Written: RTZ 1.0 (``<route xmlns="http://www.cirm.org/RTZ/1/0" version="1.0">``), one ``waypoint`` per
route point in order with ``id``, ``name`` and ``radius`` (the arrived radius, in nautical miles as RTZ
counts it), a ``leg`` with ``starboardXTD`` and ``portsideXTD`` from the hazard clearance and
``geometryType="Loxodrome"``, and an ``extensions`` element in usvmission's namespace keeping the hold time
and the arrived radius in their own units. Read: RTZ 1.0, 1.1 and 1.2 in document order (not id order),
``defaultWaypoint`` values inherited where a waypoint omits them, unknown extensions ignored.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from usvmission.atomic import write_text
from usvmission.errors import PlanFormatError
from usvmission.mission.routepoints import RoutePoint

NAMESPACES = {"1.0": "http://www.cirm.org/RTZ/1/0", "1.1": "http://www.cirm.org/RTZ/1/1", "1.2": "http://www.cirm.org/RTZ/1/2"}
#: Namespace of usvmission's own waypoint extension.
USV_NS = "urn:usvmission:rtz:1"
METRES_PER_NMI = 1852.0


def dumps(points: Sequence[RoutePoint], name: str, xtd_m: float, version: str = "1.0",
          depart_s: float | None = None) -> str:
    """RTZ text of a route; with the points' ETAs and the departure (s since 1970 UTC) also its calculated
    schedule (each waypoint's ``eta``)."""
    from lxml import etree

    from usvmission.units import iso_utc

    ns = NAMESPACES[version]
    root = etree.Element(f"{{{ns}}}route", nsmap={None: ns, "usv": USV_NS}, version=version)
    etree.SubElement(root, f"{{{ns}}}routeInfo", routeName=name, routeStatus="usvmission route; not for navigation")
    wps = etree.SubElement(root, f"{{{ns}}}waypoints")
    xtd = f"{xtd_m / METRES_PER_NMI:.6f}"
    for k, p in enumerate(points, 1):
        wp = etree.SubElement(wps, f"{{{ns}}}waypoint", id=str(k), name=p.name or f"WP{k}",
                              radius=f"{p.arrived_radius_m / METRES_PER_NMI:.9f}")
        etree.SubElement(wp, f"{{{ns}}}position", lat=f"{p.lat_deg:.9f}", lon=f"{p.lon_deg:.9f}")
        etree.SubElement(wp, f"{{{ns}}}leg", starboardXTD=xtd, portsideXTD=xtd, geometryType="Loxodrome")
        ext = etree.SubElement(wp, f"{{{ns}}}extensions")
        ours = etree.SubElement(ext, f"{{{USV_NS}}}waypoint", holdSeconds=f"{p.hold_s:g}",
                                arrivedRadiusMetres=f"{p.arrived_radius_m:g}")
        if p.eta_s is not None:
            ours.set("etaSeconds", f"{p.eta_s:g}")
    if depart_s is not None and points and all(p.eta_s is not None for p in points):
        calc = etree.SubElement(etree.SubElement(etree.SubElement(root, f"{{{ns}}}schedules"), f"{{{ns}}}schedule",
                                                 id="1", name="usvmission"), f"{{{ns}}}calculated")
        element = "sheduleElement" if version == "1.0" else "scheduleElement"  # RTZ 1.0's schema spells it so
        for k, p in enumerate(points, 1):
            etree.SubElement(calc, f"{{{ns}}}{element}", waypointId=str(k), eta=iso_utc(depart_s + float(p.eta_s or 0.0)))
    return str(etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True).decode("utf-8"))


def write_rtz(points: Sequence[RoutePoint], path: str | Path, name: str, xtd_m: float,
              depart_s: float | None = None) -> None:
    """Write an ``.rtz`` file atomically (with its schedule where the points have ETAs and ``depart_s`` is given)."""
    write_text(path, dumps(points, name, xtd_m, depart_s=depart_s))


def _float(text: str | None) -> float | None:
    try:
        return None if text is None else float(text)
    except ValueError:
        return None


def loads(data: bytes, path: str = "<string>") -> list[RoutePoint]:
    """
    The waypoints of an RTZ 1.0, 1.1 or 1.2 route, in document order.

    Raises
    ------
    PlanFormatError
        Not XML, not an RTZ route, or a waypoint without a valid position.
    """
    from lxml import etree

    try:
        root = etree.fromstring(data, parser=etree.XMLParser(resolve_entities=False, no_network=True))
    except etree.XMLSyntaxError as exc:
        raise PlanFormatError(path, f"line {exc.lineno}", str(exc.msg)[:60], "RTZ XML") from None
    ns = etree.QName(root).namespace or ""
    if etree.QName(root).localname != "route" or ns not in NAMESPACES.values():
        raise PlanFormatError(path, "root element", etree.QName(root).text, f"<route> in one of {', '.join(NAMESPACES.values())}")
    q = f"{{{ns}}}"
    default_radius = None
    default = root.find(f"{q}waypoints/{q}defaultWaypoint")
    if default is not None:
        default_radius = _float(default.get("radius"))
    out = []
    for k, wp in enumerate(root.iterfind(f"{q}waypoints/{q}waypoint"), 1):
        pos = wp.find(f"{q}position")
        lat = _float(pos.get("lat")) if pos is not None else None
        lon = _float(pos.get("lon")) if pos is not None else None
        if lat is None or lon is None or not (-90 <= lat <= 90 and -180 <= lon <= 180):
            raise PlanFormatError(path, f"waypoint {k} (id {wp.get('id')}) position",
                                  None if pos is None else dict(pos.attrib), "lat in -90..90 and lon in -180..180")
        radius_nmi = _float(wp.get("radius"))
        radius_nmi = default_radius if radius_nmi is None else radius_nmi
        hold, arrived = 0.0, (radius_nmi or 0.0) * METRES_PER_NMI
        ours = wp.find(f"{q}extensions/{{{USV_NS}}}waypoint")
        if ours is not None:
            hold = _float(ours.get("holdSeconds")) or 0.0
            mine = _float(ours.get("arrivedRadiusMetres"))
            arrived = arrived if mine is None else mine
        out.append(RoutePoint(lat, lon, wp.get("name") or "", hold, arrived))
    if len(out) < 2:
        raise PlanFormatError(path, "waypoints", len(out), "at least two waypoints")
    return out


def read_rtz(path: str | Path) -> list[RoutePoint]:
    """Read an ``.rtz`` file's waypoints."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise PlanFormatError(str(path), "file", exc.strerror or "unreadable", "a readable RTZ file") from None
    return loads(data, str(path))
