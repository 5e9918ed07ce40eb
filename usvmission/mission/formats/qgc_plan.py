"""
QGroundControl ``.plan`` files (JSON): writer and strict reader.

Written as QGC's loader requires: all six top-level keys; ``mission`` version 2
with ``firmwareType`` 3 (ArduPilot), ``vehicleType`` 11 (surface boat),
``cruiseSpeed``, ``plannedHomePosition``; ``SimpleItem``s with 7 params and, on
positional items, the three altitude keys; ``geoFence`` version 2 with
polygons (version 1, explicit ``inclusion``) and circles; ``rallyPoints``
version 2. ArduPilot's home is not an item in the file: it is
``plannedHomePosition`` (and becomes seq 0 again on reading).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from usvmission.atomic import write_text
from usvmission.errors import MISSING, PlanFormatError
from usvmission.mission.items import Mission, MissionItem, renumber, to_e7
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType
from usvmission.units import iso_utc

FIRMWARE_ARDUPILOT = 3
FIRMWARE_PX4 = 12
VEHICLE_SURFACE_BOAT = 11
#: Our key in a .plan item: ``{"eta_s": seconds after departure, "eta": ISO time}`` (QGroundControl and MAVSDK skip it).
ETA_KEY = "usvmission"
_POSITIONAL = {MavCmd.NAV_WAYPOINT, MavCmd.NAV_LOITER_UNLIM, MavCmd.NAV_LOITER_TIME, MavCmd.NAV_LOITER_TURNS}
ALT_MODE_RELATIVE = 1


def _num(v: float) -> float | None:
    return None if math.isnan(v) else v


def _simple_item(item: MissionItem, jump_id: int, eta_s: float | None = None, depart_s: float | None = None
                 ) -> dict[str, Any]:
    positional = item.command in _POSITIONAL
    lat = item.x / 1e7 if positional else 0
    lon = item.y / 1e7 if positional else 0
    out: dict[str, Any] = {
        "type": "SimpleItem", "autoContinue": bool(item.autocontinue), "command": int(item.command),
        "doJumpId": jump_id, "frame": int(item.frame),
        "params": [_num(item.param1), _num(item.param2), _num(item.param3), _num(item.param4), lat, lon, item.z],
    }
    if positional:
        out.update({"AltitudeMode": ALT_MODE_RELATIVE, "Altitude": item.z, "AMSLAltAboveTerrain": None})
    if eta_s is not None:  # ours: when the boat is there (ground stations ignore a key they do not know)
        out[ETA_KEY] = {"eta_s": eta_s, **({"eta": iso_utc(depart_s + eta_s)} if depart_s is not None else {})}
    return out


def _polygons(fence: tuple[MissionItem, ...]) -> list[dict[str, Any]]:
    polys: list[dict[str, Any]] = []
    k = 0
    while k < len(fence):
        item = fence[k]
        n = int(item.param1)
        ring = fence[k : k + n]
        polys.append({"version": 1, "inclusion": item.command == MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                      "polygon": [[v.x / 1e7, v.y / 1e7] for v in ring]})
        k += max(n, 1)
    return polys


def dumps(mission: Mission) -> str:
    """A mission as ``.plan`` JSON text, each item with its ETA where the mission has them (:data:`ETA_KEY`)."""
    first = 1 if mission.dialect == "ardupilot" else 0
    items = mission.items[first:]
    etas = mission.etas()
    item_etas = list(etas[first:]) if etas is not None else [None] * len(items)
    circles = [{"version": 1, "inclusion": it.command == MavCmd.NAV_FENCE_CIRCLE_INCLUSION,
                "circle": {"center": [it.x / 1e7, it.y / 1e7], "radius": it.param1}}
               for it in mission.fence if it.command in (MavCmd.NAV_FENCE_CIRCLE_INCLUSION, MavCmd.NAV_FENCE_CIRCLE_EXCLUSION)]
    vertices = tuple(it for it in mission.fence if it.command in (MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION,
                                                                   MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION))
    plan = {
        "fileType": "Plan",
        "groundStation": "usvmission",
        "version": 1,
        "mission": {
            "version": 2,
            "firmwareType": FIRMWARE_ARDUPILOT if mission.dialect == "ardupilot" else FIRMWARE_PX4,
            "vehicleType": VEHICLE_SURFACE_BOAT,
            "cruiseSpeed": mission.cruise_speed_mps,
            "hoverSpeed": mission.cruise_speed_mps,
            "globalPlanAltitudeMode": ALT_MODE_RELATIVE,
            "plannedHomePosition": [to_e7(mission.home_lat_deg) / 1e7, to_e7(mission.home_lon_deg) / 1e7, 0],
            "items": [_simple_item(it, k + 1, eta, mission.depart_s) for k, (it, eta) in enumerate(zip(items, item_etas))],
        },
        "geoFence": {"version": 2, "circles": circles, "polygons": _polygons(vertices)},
        "rallyPoints": {"version": 2, "points": [[it.x / 1e7, it.y / 1e7, it.z] for it in mission.rally]},
    }
    return json.dumps(plan, indent=1)


def write_plan(mission: Mission, path: str | Path) -> None:
    """Write a ``.plan`` file atomically."""
    write_text(path, dumps(mission) + "\n")


#: JSON kinds in a reader's words.
_KIND_WORDS = {str: "text", int: "a whole number", float: "a number", list: "a list", dict: "an object", bool: "true or false"}


def _kind_words(kind: type | tuple[type, ...]) -> str:
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if set(kinds) == {int, float}:
        return "a number"
    return " or ".join(_KIND_WORDS.get(k, k.__name__) for k in kinds)


def _require(obj: Any, key: str, where: str, path: str, kind: type | tuple[type, ...]) -> Any:
    if not isinstance(obj, dict) or key not in obj:
        raise PlanFormatError(path, f"{where}{key}", MISSING, f"{_kind_words(kind)} (the key is missing)")
    value = obj[key]
    if not isinstance(value, kind) or (isinstance(value, bool) and kind in (int, float, (int, float))):
        raise PlanFormatError(path, f"{where}{key}", value, _kind_words(kind))
    return value


def _version(obj: Any, where: str, path: str, supported: int) -> None:
    v = _require(obj, "version", where, path, int)
    if v != supported:
        raise PlanFormatError(path, f"{where}version", v, str(supported))


def _float(v: Any, key: str, path: str) -> float:
    if v is None:
        return math.nan
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise PlanFormatError(path, key, v, "a number or null")
    return float(v)


def _eta(raw: Any) -> float | None:
    """An item's ETA as we write it (:data:`ETA_KEY`), or None (another program's file, or one edited since)."""
    ours = raw.get(ETA_KEY) if isinstance(raw, dict) else None
    eta = ours.get("eta_s") if isinstance(ours, dict) else None
    return float(eta) if isinstance(eta, (int, float)) and not isinstance(eta, bool) and math.isfinite(eta) else None


def _read_item(raw: Any, k: int, path: str) -> MissionItem:
    where = f"mission.items[{k}]."
    kind = _require(raw, "type", where, path, str)
    if kind != "SimpleItem":
        raise PlanFormatError(path, f"{where}type", kind, "SimpleItem (complex items such as surveys are not supported)")
    command = _require(raw, "command", where, path, int)
    frame = _require(raw, "frame", where, path, int)
    auto = _require(raw, "autoContinue", where, path, bool)
    params = _require(raw, "params", where, path, list)
    if len(params) != 7:
        raise PlanFormatError(path, f"{where}params", params, "a list of exactly 7 values")
    vals = [_float(v, f"{where}params[{i}]", path) for i, v in enumerate(params)]
    try:
        cmd, frm = MavCmd(command), MavFrame(frame)
    except ValueError:
        raise PlanFormatError(path, f"{where}command/frame", (command, frame),
                              f"commands {[c.value for c in MavCmd]}, frames {[f.value for f in MavFrame]}") from None
    lat, lon = vals[4], vals[5]
    return MissionItem(0, frm, cmd, 0, int(auto), vals[0], vals[1], vals[2], vals[3],
                       x=0 if math.isnan(lat) else to_e7(lat), y=0 if math.isnan(lon) else to_e7(lon),
                       z=0.0 if math.isnan(vals[6]) else vals[6])


def loads(text: str, path: str = "<string>") -> Mission:
    """
    Parse ``.plan`` JSON into a Mission (ArduPilot: home becomes item 0 again).

    Raises
    ------
    PlanFormatError
        Naming the key, the value found and what is supported.
    """
    try:
        plan = json.loads(text)
    except json.JSONDecodeError as exc:
        raise PlanFormatError(path, "(file)", f"invalid JSON at line {exc.lineno}", "a JSON object") from None
    if not isinstance(plan, dict):
        raise PlanFormatError(path, "(file)", type(plan).__name__, "a JSON object")
    file_type = _require(plan, "fileType", "", path, str)
    if file_type != "Plan":
        raise PlanFormatError(path, "fileType", file_type, "Plan")
    _require(plan, "groundStation", "", path, str)
    _version(plan, "", path, 1)
    mission = _require(plan, "mission", "", path, dict)
    _version(mission, "mission.", path, 2)
    firmware = _require(mission, "firmwareType", "mission.", path, int)
    home = _require(mission, "plannedHomePosition", "mission.", path, list)
    if len(home) != 3 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in home):
        raise PlanFormatError(path, "mission.plannedHomePosition", home, "[lat, lon, alt]")
    raw_items = _require(mission, "items", "mission.", path, list)
    items = [_read_item(raw, k, path) for k, raw in enumerate(raw_items)]
    etas = [_eta(raw) for raw in raw_items]
    dialect = "ardupilot" if firmware == FIRMWARE_ARDUPILOT else "px4"
    if dialect == "ardupilot":
        items.insert(0, MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=to_e7(home[0]), y=to_e7(home[1])))
        etas.insert(0, 0.0)
    fence_obj = _require(plan, "geoFence", "", path, dict)
    _version(fence_obj, "geoFence.", path, 2)
    fence: list[MissionItem] = []
    for k, poly in enumerate(_require(fence_obj, "polygons", "geoFence.", path, list)):
        where = f"geoFence.polygons[{k}]."
        _version(poly, where, path, 1)
        inclusion = _require(poly, "inclusion", where, path, bool)
        ring = _require(poly, "polygon", where, path, list)
        if len(ring) < 3:
            raise PlanFormatError(path, f"{where}polygon", ring, "at least 3 [lat, lon] vertices")
        cmd = MavCmd.NAV_FENCE_POLYGON_VERTEX_INCLUSION if inclusion else MavCmd.NAV_FENCE_POLYGON_VERTEX_EXCLUSION
        for v in ring:
            if not isinstance(v, list) or len(v) < 2:
                raise PlanFormatError(path, f"{where}polygon", v, "[lat, lon]")
            fence.append(MissionItem(0, MavFrame.GLOBAL, cmd, autocontinue=0, param1=float(len(ring)),
                                     x=to_e7(float(v[0])), y=to_e7(float(v[1]))))
    for k, circ in enumerate(_require(fence_obj, "circles", "geoFence.", path, list)):
        where = f"geoFence.circles[{k}]."
        inclusion = _require(circ, "inclusion", where, path, bool)
        c = _require(circ, "circle", where, path, dict)
        centre = _require(c, "center", where + "circle.", path, list)
        radius = _require(c, "radius", where + "circle.", path, (int, float))
        cmd = MavCmd.NAV_FENCE_CIRCLE_INCLUSION if inclusion else MavCmd.NAV_FENCE_CIRCLE_EXCLUSION
        fence.append(MissionItem(0, MavFrame.GLOBAL, cmd, autocontinue=0, param1=float(radius),
                                 x=to_e7(float(centre[0])), y=to_e7(float(centre[1]))))
    rally_obj = _require(plan, "rallyPoints", "", path, dict)
    _version(rally_obj, "rallyPoints.", path, 2)
    rally = [MissionItem(0, MavFrame.GLOBAL_RELATIVE_ALT, MavCmd.NAV_RALLY_POINT, autocontinue=0,
                         x=to_e7(float(p[0])), y=to_e7(float(p[1])), z=float(p[2]) if len(p) > 2 else 0.0)
             for p in _require(rally_obj, "points", "rallyPoints.", path, list)]
    speed = mission.get("cruiseSpeed", 0.0)
    return Mission(to_e7(home[0]) / 1e7, to_e7(home[1]) / 1e7, renumber(items, MissionType.MISSION),
                   renumber(fence, MissionType.FENCE), renumber(rally, MissionType.RALLY),
                   cruise_speed_mps=float(speed) if isinstance(speed, (int, float)) else 0.0, dialect=dialect,
                   eta_s=tuple(e for e in etas if e is not None) if None not in etas else ())


def read_plan(path: str | Path) -> Mission:
    """Read a ``.plan`` file (see :func:`loads`)."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise PlanFormatError(str(path), "(file)", exc.strerror, "a readable .plan file") from None
    except UnicodeDecodeError:
        raise PlanFormatError(str(path), "(file)", "binary data", "UTF-8 JSON") from None
    return loads(text, str(path))
