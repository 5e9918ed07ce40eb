"""
Ordering task points between a fixed start and goal, and sharing them among boats.

``exact`` (Held-Karp), ``aco`` (the paper's improved ant colony, eq. 20-25), ``local`` (2-opt/Or-opt),
``solve`` (the solver front: auto, exact, aco); ``jobs`` (what a fleet shares), ``route_first`` (one order cut
among boats), ``vrp`` (the fleet split with OR-Tools, its only user). Works on cost matrices only; may import
``errors``.
"""
