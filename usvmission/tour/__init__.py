"""
Ordering task points between a fixed start and goal.

``exact`` (Held-Karp), ``aco`` (the paper's improved ant colony, eq. 20-25), ``local`` (2-opt/Or-opt),
``solve`` (the solver front: auto, exact, aco). Works on cost matrices only; may import ``errors``.
"""
