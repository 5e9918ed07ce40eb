"""
Two-point planning and the cost network.

``search`` (improved A* and baselines), ``smooth`` (the paper's smoothing and our refinement), ``turns``
(eq. 19), ``route`` (a route value from a search), ``network`` (the sailing-cost network between points).
May import: ``grid``, ``errors``, ``geo``, ``vessel``.
"""
