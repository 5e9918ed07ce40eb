"""
QGC WPL 110 ``.waypoints`` files (Mission Planner, MAVProxy): writer and reader.

Header ``QGC WPL 110``, then one tab-separated line of 12 columns per item:
``INDEX CURRENT FRAME COMMAND P1 P2 P3 P4 LAT LON ALT AUTOCONTINUE``; row 0 is
ArduPilot's home. Latitude and longitude are written with 8 decimals (1 mm),
more than the 7 of degE7, so positions round-trip exactly. No fence or rally.
"""

from __future__ import annotations

import math
from pathlib import Path

from usvmission.atomic import write_text
from usvmission.errors import PlanFormatError
from usvmission.mission.items import Mission, MissionItem, renumber, to_e7
from usvmission.mission.mavenums import MavCmd, MavFrame, MissionType

HEADER = "QGC WPL 110"


def _fmt(v: float) -> str:
    return "nan" if math.isnan(v) else repr(float(v))


def dumps(mission: Mission) -> str:
    """A mission as WPL 110 text (home first)."""
    lines = [HEADER]
    items = list(mission.items)
    if mission.dialect != "ardupilot":
        items.insert(0, MissionItem(0, MavFrame.GLOBAL, MavCmd.NAV_WAYPOINT, x=to_e7(mission.home_lat_deg),
                                    y=to_e7(mission.home_lon_deg)))
    for k, it in enumerate(items):
        frame = MavFrame.GLOBAL if k == 0 else it.frame
        lines.append("\t".join([
            str(k), "1" if k == 0 else "0", str(int(frame)), str(int(it.command)),
            _fmt(it.param1), _fmt(it.param2), _fmt(it.param3), _fmt(it.param4),
            f"{it.x / 1e7:.8f}", f"{it.y / 1e7:.8f}", f"{it.z:.6f}", str(int(it.autocontinue)),
        ]))
    return "\n".join(lines) + "\n"


def write_waypoints(mission: Mission, path: str | Path) -> None:
    """Write a ``.waypoints`` file atomically."""
    write_text(path, dumps(mission))


def loads(text: str, path: str = "<string>", dialect: str = "ardupilot") -> Mission:
    """
    Parse WPL 110 text; row 0 becomes home.

    Raises
    ------
    PlanFormatError
        Bad header, a line without 12 tab-separated fields, a value that is not a number.
    """
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines or not lines[0].strip().startswith("QGC WPL 110"):
        raise PlanFormatError(path, "header", lines[0][:40] if lines else "", HEADER)
    items: list[MissionItem] = []
    for n, line in enumerate(lines[1:], start=2):
        fields = line.split("\t")
        if len(fields) != 12:
            raise PlanFormatError(path, f"line {n}", f"{len(fields)} fields", "12 tab-separated fields")
        try:
            idx, cur, frame, cmd = (int(v) for v in fields[:4])
            p1, p2, p3, p4, lat, lon, alt = (float(v) for v in fields[4:11])
            auto = int(fields[11])
            item = MissionItem(idx, MavFrame(frame), MavCmd(cmd), cur, auto, p1, p2, p3, p4, to_e7(lat), to_e7(lon), alt)
        except ValueError:
            raise PlanFormatError(path, f"line {n}", line.strip()[:60],
                                  "numbers, with a MAV_FRAME and a MAV_CMD usvmission knows") from None
        items.append(item)
    if not items:
        raise PlanFormatError(path, "items", 0, "at least the home row")
    home = items[0]
    if dialect == "ardupilot":
        items[0] = MissionItem(0, MavFrame.GLOBAL_INT, MavCmd.NAV_WAYPOINT, x=home.x, y=home.y)
    else:
        items = items[1:]
    speed = next((it.param2 for it in items if it.command == MavCmd.DO_CHANGE_SPEED), 0.0)
    return Mission(home.lat_deg, home.lon_deg, renumber(items, MissionType.MISSION), cruise_speed_mps=speed, dialect=dialect)


def read_waypoints(path: str | Path) -> Mission:
    """Read a ``.waypoints`` file."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise PlanFormatError(str(path), "(file)", exc.strerror, "a readable .waypoints file") from None
    return loads(text, str(path))
