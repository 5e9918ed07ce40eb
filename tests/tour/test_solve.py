"""Ordering: exact against brute force, the paper's Table 3, the ACO, local search."""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tests.conftest import ROOT
from usvmission.cli.main import main
from usvmission.errors import TourError
from usvmission.tour.aco import AcoParams
from usvmission.tour.solve import TourParams, path_length, read_matrix_csv, solve_tour

TABLE3 = ROOT / "tests" / "data" / "paper_table3.csv"


def brute_force(d: np.ndarray, s: int, t: int) -> float:
    inner = [i for i in range(len(d)) if i not in (s, t)]
    return min(path_length(d, (s, *p, t)) for p in itertools.permutations(inner))


def random_matrix(seed: int, n: int, symmetric: bool = True) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pts = rng.uniform(0, 100, (n, 2))
    d = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1))
    if not symmetric:
        d = d + rng.uniform(0, 10, d.shape)
        np.fill_diagonal(d, 0)
    return d


def test_table3_default_is_the_proven_optimum() -> None:
    """On the paper's Table 3 the default solver returns the brute-force optimum, shorter than the paper's 79.70."""
    names, d = read_matrix_csv(TABLE3)
    tour = solve_tour(d, 0, len(names) - 1)
    assert tour.length == pytest.approx(brute_force(d, 0, len(names) - 1))
    paper = ["S0", "6", "3", "1", "7", "2", "4", "5", "8", "G0"]
    assert path_length(d, [names.index(p) for p in paper]) == pytest.approx(79.70)
    assert tour.length < 79.70 - 3


def test_table3_paper_aco_with_fixed_seed() -> None:
    """The paper's colony alone, seed 0: its length is recorded and repeatable, never below the optimum."""
    names, d = read_matrix_csv(TABLE3)
    a = solve_tour(d, 0, len(names) - 1, TourParams(solver="aco"), seed=0)
    b = solve_tour(d, 0, len(names) - 1, TourParams(solver="aco"), seed=0)
    assert a.order == b.order and a.length == b.length
    assert a.length >= brute_force(d, 0, len(names) - 1) - 1e-9
    assert a.length == pytest.approx(76.29)  # recorded: seed 0 finds the optimum on Table 3
    assert len(a.history) == AcoParams().thresholds[2]
    assert all(x >= y for x, y in zip(a.history, a.history[1:]))


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 8), st.booleans())
def test_exact_equals_brute_force(seed: int, n: int, symmetric: bool) -> None:
    """Held-Karp equals brute force for n <= 8, symmetric or not."""
    d = random_matrix(seed, n, symmetric)
    tour = solve_tour(d, 0, n - 1, TourParams(solver="exact"))
    assert tour.length == pytest.approx(brute_force(d, 0, n - 1))


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 10_000), st.integers(3, 30), st.sampled_from(["auto", "exact", "aco"]))
def test_every_solver_returns_a_path_from_start_to_goal(seed: int, n: int, solver: str) -> None:
    """A permutation of all points, start first, goal last, with its true length."""
    if solver == "exact" and n > 14:
        n = 14
    d = random_matrix(seed, n)
    rng = np.random.default_rng(seed)
    s, t = (int(v) for v in rng.choice(n, 2, replace=False))
    params = TourParams(solver=solver, aco=AcoParams(thresholds=(5, 10, 20)))  # type: ignore[arg-type]
    tour = solve_tour(d, s, t, params, seed)
    assert sorted(tour.order) == list(range(n))
    assert tour.order[0] == s and tour.order[-1] == t
    assert tour.length == pytest.approx(path_length(d, tour.order))


def test_auto_beats_plain_aco_on_a_larger_instance() -> None:
    """Past the exact limit auto (ACO + 2-opt/Or-opt + ILS) is no worse than the colony alone."""
    d = random_matrix(3, 40)
    fast = AcoParams(thresholds=(10, 20, 40))
    aco = solve_tour(d, 0, 39, TourParams(solver="aco", aco=fast))
    auto = solve_tour(d, 0, 39, TourParams(solver="auto", aco=fast))
    assert auto.solver == "aco+ls" and auto.length <= aco.length + 1e-9


def test_unreachable_point_is_an_error() -> None:
    """A point with no arcs cannot be toured."""
    d = random_matrix(1, 6)
    d[2, :] = np.inf
    d[:, 2] = np.inf
    with pytest.raises(TourError, match="no order"):
        solve_tour(d, 0, 5)


def test_tour_cli_json(capsys) -> None:  # type: ignore[no-untyped-def]
    """`usvmission tour --matrix` prints order, length, solver and time."""
    assert main(["tour", "--matrix", str(TABLE3), "--start", "S0", "--goal", "G0", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["order"][0] == "S0" and data["order"][-1] == "G0" and data["solver"] == "exact"
    assert data["length"] == pytest.approx(76.29)


def test_bad_matrix(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """A malformed CSV: one line naming the cell."""
    bad = tmp_path / "m.csv"
    bad.write_text(",a,b,c\na,,1,x\nb,1,,2\nc,1,2,\n")
    assert main(["tour", "--matrix", str(bad)]) == 1
    assert "'x' is not a non-negative number" in capsys.readouterr().err


def test_evaporation_follows_eq25() -> None:
    """rho starts at 0.5, decays by 0.98 only after N stalled cycles, and never drops below rho_min."""
    names, d = read_matrix_csv(TABLE3)
    params = AcoParams(stall_cycles=10, rho_min=0.2)
    tour = solve_tour(d, 0, len(names) - 1, TourParams(solver="aco", aco=params), seed=1)
    rho = np.array(tour.rho)
    assert rho[0] == pytest.approx(0.5) and rho.min() == pytest.approx(0.2)
    steps = rho[1:] / rho[:-1]
    assert np.all((np.isclose(steps, 1.0)) | (np.isclose(steps, 0.98)) | (np.isclose(rho[1:], 0.2)))
    first_decay = int(np.argmax(~np.isclose(rho, 0.5)))
    assert first_decay >= params.stall_cycles - 1


def test_unknown_start_name(capsys) -> None:  # type: ignore[no-untyped-def]
    """--start naming no point: one line, exit 1."""
    assert main(["tour", "--matrix", str(TABLE3), "--start", "nope"]) == 1
    err = capsys.readouterr().err
    assert "start 'nope' is not a point" in err and err.count("\n") == 1


MATRIX = [[0, 3, 4, 2], [3, 0, 1, 5], [4, 1, 0, 2], [2, 5, 2, 0]]


def write_csv(path: Path, rows: list[list[object]]) -> Path:
    path.write_text("\n".join(",".join("" if v is None else str(v) for v in row) for row in rows) + "\n")
    return path


@pytest.mark.parametrize("layout", ["plain", "header", "names", "both", "numeric names"])
def test_matrix_layouts_are_told_by_shape(tmp_path: Path, layout: str) -> None:
    """Headerless numeric 4x4 is 4 points (not a header and 3); header row and/or name column detected."""
    names = ["a", "b", "c", "d"] if layout != "numeric names" else ["10", "20", "30", "40"]
    rows: list[list[object]] = [list(r) for r in MATRIX]
    if layout in ("names", "both", "numeric names"):
        rows = [[n, *r] for n, r in zip(names, rows)]
    if layout in ("header", "both", "numeric names"):
        rows = [([""] if layout != "header" else []) + names, *rows]
    got_names, d = read_matrix_csv(write_csv(tmp_path / "m.csv", rows))
    assert got_names == (["0", "1", "2", "3"] if layout == "plain" else names)
    assert d.tolist() == [[float(v) for v in r] for r in MATRIX]


@pytest.mark.parametrize("rows, needle", [
    ([[0, 1, 2], [1, 0], [2, 1, 0]], "every row must have the same number (line 2 has 2)"),
    ([[0, 1, 2, 3], [1, 0, 3, 4]], "2 rows of 4 cells is not a square matrix"),
    ([[0, 1], [-1, 0]], "'-1' is not a non-negative number"),
    ([[0, "x"], [1, 0]], "row '0', column '1': 'x' is not a non-negative number"),
    ([["a", "a"], [0, 1], [1, 0]], "names must be non-empty and unique"),
    ([[0]], "need at least two points"),
])
def test_bad_matrices_are_one_clear_error(tmp_path: Path, rows: list[list[object]], needle: str) -> None:
    with pytest.raises(TourError, match=re.escape(needle)):
        read_matrix_csv(write_csv(tmp_path / "m.csv", rows))
