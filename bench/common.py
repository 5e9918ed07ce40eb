"""Shared helpers for the benchmarks: real cells, grids of a given size, query pairs, memory."""

from __future__ import annotations

import math
import os
import resource
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
SHARED = ROOT.parent / "shared" / "charts"


def cell(name: str) -> Path:
    path = SHARED / name
    if not path.exists():
        sys.exit(f"benchmark needs {path} (../shared/charts beside the clone)")
    return path


def side_for_cells(area, n_cells: float) -> float:  # type: ignore[no-untyped-def]
    """Hex side (m) giving about ``n_cells`` over the coverage bbox of a navigable area."""
    import shapely

    x0, y0, x1, y1 = shapely.bounds(area.coverage)
    return math.sqrt((x1 - x0) * (y1 - y0) / (1.5 * math.sqrt(3) * n_cells))


def rss_mb() -> float:
    """Peak resident memory of this process so far (MB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def reachable(env, start: tuple[int, int]) -> np.ndarray:  # type: ignore[no-untyped-def]
    """Cells reachable from ``start`` (bool array), by one full Dijkstra sweep."""
    from usvmission.routing.search import Workspace, run_search

    ws = Workspace(env.grid.size)
    src = start[0] * env.grid.ncols + start[1]
    run_search(env, src, np.empty(0, dtype=np.int64), "dijkstra", ws)
    return (ws.stamp == 2 * ws.qid + 1).reshape(env.grid.shape)


def far_pairs(env, k: int, seed: int = 0, min_frac: float = 0.5, max_apart: float = math.inf) -> list[tuple[tuple[int, int], tuple[int, int]]]:  # type: ignore[no-untyped-def]
    """k pairs of cells in the largest water body, at least ``min_frac`` of its extent and at most ``max_apart`` cells apart."""
    rng = np.random.default_rng(seed)
    nav = np.argwhere(env.navigable)
    best = None
    for _ in range(4):
        a = tuple(int(v) for v in nav[rng.integers(len(nav))])
        comp = reachable(env, a)
        if best is None or comp.sum() > best.sum():
            best = comp
    cells = np.argwhere(best)
    span = np.ptp(cells, axis=0).max()
    out = []
    tries = 0
    while len(out) < k and tries < 10000:
        tries += 1
        i, j = rng.integers(len(cells), size=2)
        apart = np.abs(cells[i] - cells[j]).max()
        if min_frac * span <= apart <= max_apart:
            out.append((tuple(int(v) for v in cells[i]), tuple(int(v) for v in cells[j])))
    return out


def timed(fn, *args, repeat: int = 3):  # type: ignore[no-untyped-def]
    """Best wall time of ``repeat`` calls, and the last result."""
    best = math.inf
    out = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn(*args)
        best = min(best, time.perf_counter() - t0)
    return best, out


def cpu_note() -> str:
    return f"{os.cpu_count()} cores, numpy {np.__version__}"
