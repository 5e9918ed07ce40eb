"""
Mission file formats, each a reader and a writer: ``qgc_plan`` (QGroundControl ``.plan``), ``wpl``
(Mission Planner WPL 110 ``.waypoints``), ``geojson``. May import ``mission``, ``errors``, ``atomic``.
"""
