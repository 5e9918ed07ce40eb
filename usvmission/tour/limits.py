"""
The tour solvers' limits and the cost-matrix file format, without the solvers (so the command line can say them
without loading the compiled kernels).
"""

#: Most task points the exact solver (Held-Karp) orders.
MAX_EXACT_TASKS = 22
#: Task points up to which ``auto`` orders exactly (Held-Karp); beyond, ACO with local search.
AUTO_EXACT_MAX_TASKS = 18
#: What ``read_matrix_csv`` takes (shown by ``usvmission tour --help``).
MATRIX_FORMAT = (
    "a square CSV of non-negative costs, row i column j = cost from point i to point j (an empty cell: no arc; "
    "the diagonal is ignored); optionally a header row of point names and/or a first column of names "
    "(with both, the top-left cell is empty, and a matrix without names has a number there); without names "
    "the points are called 0, 1, 2, ...")
