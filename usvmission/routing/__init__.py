"""
Two-point planning and the cost network.

``search`` (improved A* and baselines, direction-aware in traffic lanes), ``smooth`` (the paper's smoothing
and our refinement), ``turns`` (eq. 19), ``route`` (a route value from a search, with turn arcs repaired or
reported), ``passage`` (the areas and zones of confidence a route passes), ``network`` (the sailing-cost
network between points), ``leg_matrix`` (sailing distances between many points), ``deconflict`` (boats in
space and time). May import: ``grid``, ``charts``, ``errors``, ``geo``, ``vessel``.
"""
