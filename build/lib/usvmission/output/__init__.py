"""
What a person reads: pictures and reports.

``plot`` (the only matplotlib user), ``report`` (the plan report), ``grid_geojson``, ``route_geojson``,
``track_geojson``. May import ``grid``, ``routing``, ``planner``, ``atomic``.
"""
