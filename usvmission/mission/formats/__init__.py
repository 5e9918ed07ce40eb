"""
Mission file formats, each a reader and a writer: ``qgc_plan`` (QGroundControl ``.plan``), ``wpl``
(Mission Planner WPL 110 ``.waypoints``), ``geojson``, ``param``, ``gpx`` (GPX 1.1 routes and tracks, the
only gpxpy user) and ``rtz`` (RTZ 1.0-1.2 route exchange, the only lxml user). May import ``mission``,
``errors``, ``atomic``.
"""
