"""
Ordering the task points: an open path from the start through every task point
to the goal, on a cost matrix.

Solvers (``solver``):

* ``"aco"`` - the paper's improved ACO alone (:mod:`usvmission.tour_aco`);
* ``"exact"`` - Held-Karp dynamic programming (:mod:`usvmission.tour_exact`);
* ``"auto"`` (default) - exact while it is affordable (at most
  ``exact_max_tasks`` task points), else the ACO with every cycle's best tour
  polished by 2-opt/Or-opt, then iterated local search on the result.
"""

from __future__ import annotations

import csv
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import numpy as np
import numpy.typing as npt

from usvmission.errors import TourError
from usvmission.tour.aco import AcoParams, run_aco
from usvmission.tour.exact import held_karp
from usvmission.tour.limits import AUTO_EXACT_MAX_TASKS, MATRIX_FORMAT, MAX_EXACT_TASKS
from usvmission.tour.local import local_search_kernel, perturbed_search_kernel

FloatArray = npt.NDArray[np.float64]
Solver = Literal["auto", "exact", "aco"]


@dataclass(frozen=True)
class TourParams:
    """
    Parameters of ordering.

    Parameters
    ----------
    solver
        ``"auto"``, ``"exact"`` or ``"aco"``.
    exact_max_tasks
        Largest number of task points ``"auto"`` solves exactly.
    aco
        Parameters of the colony.
    kicks
        Iterated-local-search kicks after the colony (``"auto"`` on large instances).
    """

    solver: Solver = "auto"
    exact_max_tasks: int = AUTO_EXACT_MAX_TASKS
    aco: AcoParams = field(default_factory=AcoParams)
    kicks: int = 200

    def __post_init__(self) -> None:
        if self.solver not in ("auto", "exact", "aco"):
            raise ValueError(f"solver must be auto, exact or aco, got {self.solver!r}")
        if not 0 <= self.exact_max_tasks <= MAX_EXACT_TASKS:
            raise ValueError(f"exact_max_tasks must be in 0..{MAX_EXACT_TASKS}")


@dataclass(frozen=True)
class Tour:
    """A visiting order: indices into the matrix, start first, goal last."""

    order: tuple[int, ...]
    length: float
    solver: str
    time_s: float
    history: tuple[float, ...] = ()
    rho: tuple[float, ...] = ()
    iteration_best: tuple[float, ...] = ()
    iteration_mean: tuple[float, ...] = ()

    def names(self, labels: list[str]) -> list[str]:
        """The order as point names."""
        return [labels[i] for i in self.order]


def path_length(d: FloatArray, order: npt.ArrayLike) -> float:
    """Total cost of visiting ``order`` in turn."""
    o = np.asarray(order, dtype=np.int64)
    return float(d[o[:-1], o[1:]].sum())


def _check(d: FloatArray, start: int, goal: int) -> FloatArray:
    m = np.asarray(d, dtype=np.float64)
    if m.ndim != 2 or m.shape[0] != m.shape[1]:
        raise TourError(f"cost matrix must be square, got shape {m.shape}")
    n = m.shape[0]
    if n < 2:
        raise TourError("need at least a start and a goal")
    if not (0 <= start < n and 0 <= goal < n) or start == goal:
        raise TourError(f"start {start} and goal {goal} must be two different points of {n}")
    off = ~np.eye(n, dtype=bool)
    if np.isnan(m[off]).any() or (m[off] < 0).any():
        raise TourError("cost matrix has negative or NaN entries")
    m = m.copy()
    np.fill_diagonal(m, 0.0)
    return m


def solve_tour(d: FloatArray, start: int, goal: int, params: TourParams = TourParams(), seed: int = 0) -> Tour:
    """
    Order all points of ``d`` into a path from ``start`` to ``goal``.

    ``d[i, j]`` is the cost from i to j; ``inf`` means no arc.

    Raises
    ------
    TourError
        The matrix is malformed or no order joins all points.
    """
    m = _check(d, start, goal)
    n = m.shape[0]
    t0 = time.perf_counter()
    history: tuple[float, ...] = ()
    rho: tuple[float, ...] = ()
    colony = np.empty((0, 2))
    tasks = n - 2
    if params.solver == "exact" or (params.solver == "auto" and tasks <= params.exact_max_tasks):
        order, length = held_karp(m, start, goal)
        solver = "exact"
    elif params.solver == "aco":
        order, length, hist, rhos, colony = run_aco(m, start, goal, params.aco, seed)
        history = tuple(float(v) for v in hist)
        rho = tuple(float(v) for v in rhos)
        solver = "aco"
    else:
        # fewer cycles on large instances: each cycle's best is polished by 2-opt/Or-opt, then ILS refines
        t3 = params.aco.thresholds[2] if n <= 150 else (100 if n <= 300 else 50)
        scale = t3 / params.aco.thresholds[2]
        t1, t2 = (max(1, int(params.aco.thresholds[k] * scale)) for k in (0, 1))
        aco = AcoParams(**{**params.aco.__dict__, "polish": True, "ants": params.aco.ants or min(n, 20),
                           "thresholds": (t1, max(t1 + 1, t2), max(t2 + 2, t3))})
        order, length, hist, _, colony = run_aco(m, start, goal, aco, seed)
        history = tuple(float(v) for v in hist)
        if len(order) == n:
            order = perturbed_search_kernel(m, order, params.kicks, seed)
            length = path_length(m, order)
        solver = "aco+ls"
    if len(order) != n or not math.isfinite(length):
        raise TourError("no order visits every point: some points have no arcs joining them")
    return Tour(tuple(int(v) for v in order), float(length), solver, time.perf_counter() - t0, history, rho,
                tuple(float(v) for v in colony[:, 0]), tuple(float(v) for v in colony[:, 1]))


def polish(d: FloatArray, order: npt.ArrayLike) -> tuple[int, ...]:
    """2-opt/Or-opt an existing order."""
    return tuple(int(v) for v in local_search_kernel(np.ascontiguousarray(d, dtype=np.float64), np.asarray(order, dtype=np.int64)))


def _number(text: str) -> float | None:
    """A cost cell: a float, inf for an empty cell, None if it is not a number."""
    s = text.strip()
    if not s:
        return math.inf
    try:
        value = float(s)
    except ValueError:
        return None
    return value if not math.isnan(value) else None


def read_matrix_csv(path: str | Path) -> tuple[list[str], FloatArray]:
    """
    Read a cost matrix (see :data:`MATRIX_FORMAT`).

    The layout is told by its shape: n x n numbers (no names), n + 1 rows of n (a header row), n rows of
    n + 1 (a name column), or n + 1 x n + 1 with an empty top-left cell (both); names are recognised by
    the shape, not by being text, so numeric point names work too.

    Raises
    ------
    TourError
        Ragged rows, not square, a cell that is not a non-negative number (naming row and column).
    """
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = [[c.strip() for c in r] for r in csv.reader(fh) if any(c.strip() for c in r)]
    except OSError as exc:
        raise TourError(f"cannot read {path}: {exc.strerror}") from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise TourError(f"{path} is not a CSV text file ({type(exc).__name__})") from None
    if not rows:
        raise TourError(f"{path} is empty; expected {MATRIX_FORMAT}")
    widths = {len(r) for r in rows}
    if len(widths) != 1:
        short = min(range(len(rows)), key=lambda k: len(rows[k]))
        raise TourError(f"{path}: rows have {sorted(widths)} cells; every row must have the same number "
                        f"(line {short + 1} has {len(rows[short])})")
    r, c = len(rows), widths.pop()
    if r == c + 1:  # a header row
        header, name_col = True, False
    elif c == r + 1:  # a name column
        header, name_col = False, True
    elif r == c:  # both (top-left cell empty) or neither
        header = name_col = rows[0][0] == ""
    else:
        raise TourError(f"{path}: {r} rows of {c} cells is not a square matrix; expected {MATRIX_FORMAT}")
    body = [row[1:] if name_col else row for row in (rows[1:] if header else rows)]
    n = len(body)
    if n < 2:
        raise TourError(f"{path}: need at least two points, found {n}")
    if header:
        names = rows[0][1:] if name_col else rows[0]
    elif name_col:
        names = [row[0] for row in rows]
    else:
        names = [str(k) for k in range(n)]
    if name_col and header and names != [row[0] for row in rows[1:]]:
        raise TourError(f"{path}: the header names {names} differ from the row names {[row[0] for row in rows[1:]]}")
    if any(not name for name in names) or len(set(names)) != len(names):
        raise TourError(f"{path}: point names must be non-empty and unique, got {names}")
    d = np.full((n, n), np.inf)
    for i, row in enumerate(body):
        for j, text in enumerate(row):
            value = _number(text)
            if value is None or value < 0:
                raise TourError(f"{path}: row {names[i]!r}, column {names[j]!r}: {text!r} is not a non-negative number")
            d[i, j] = value
    np.fill_diagonal(d, 0.0)
    return names, d
