"""
MAVLink missions: the mission model, fences and rally, export from a plan, mission files.

``mavenums`` (named MAVLink enums), ``items`` (mission items and parameters), ``validate`` (item checks), ``fence``, ``export``
(a plan -> a mission), ``files`` (read and write mission files), ``resume`` (where a mission stopped, the rest
from there), ``amend`` (the rest of a running mission changed), ``formats/`` (QGC ``.plan``, WPL 110,
GeoJSON, ``.param``). May import: ``grid``, ``routing``, ``planner``, ``geo``, ``vessel``, ``errors``, ``atomic``.
Never pymavlink or MAVSDK.
"""
