"""
Ordering benchmark (issue 4): random and clustered instances of 20-500 points, open path from point 0
to point n-1. Length gap and time against LKH-3 (elkai, benchmark only) and the exact optimum where
affordable, for the paper's ACO alone and for the default solver; then the cost-network time for 20
points at about 1e6 cells with the pairwise versus one-to-all choice.

Targets: exact for n <= 16 in < 1 s; within 0.5 % of LKH-3 at 100 points in < 2 s; within 2 % at 500
points in < 20 s.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from common import ROOT, cpu_note

from usvmission.tour.aco import AcoParams
from usvmission.tour.solve import TourParams, path_length, solve_tour


def instance(kind: str, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if kind == "random":
        pts = rng.uniform(0, 100_000, (n, 2))
    else:
        centres = rng.uniform(0, 100_000, (max(2, n // 25), 2))
        pts = centres[rng.integers(len(centres), size=n)] + rng.normal(0, 3000, (n, 2))
    return np.rint(np.hypot(*(pts[:, None] - pts[None]).transpose(2, 0, 1)))


def lkh_open(d: np.ndarray, s: int, t: int) -> tuple[float, float]:
    """LKH-3 (elkai) on the open s->t path via a dummy node; costs scaled for LKH's PRECISION."""
    import elkai

    n = len(d)
    big = (n + 1) * d.max()
    scale = min(1.0, (2**31 - 1) / 100 / (big * 1.5))
    m = np.full((n + 1, n + 1), big)
    m[:n, :n] = d
    m[n, s] = m[s, n] = m[n, t] = m[t, n] = 0
    np.fill_diagonal(m, 0)
    m = np.rint(m * scale).astype(int)
    t0 = time.perf_counter()
    tour = elkai.DistanceMatrix(m.tolist()).solve_tsp(runs=1)
    el = time.perf_counter() - t0
    tour = tour[:-1] if tour[0] == tour[-1] else tour
    k = tour.index(n)
    cyc = tour[k + 1 :] + tour[:k]
    if cyc[0] != s:
        cyc = cyc[::-1]
    return path_length(d, cyc), el


def main() -> None:
    print(f"bench_tour: {cpu_note()}")
    solve_tour(instance("random", 12, 0), 0, 11)  # compile
    solve_tour(instance("random", 30, 0), 0, 29, TourParams(solver="aco", aco=AcoParams(thresholds=(1, 2, 3))))
    for n in (10, 14, 16, 18):
        d = instance("random", n, n)
        t0 = time.perf_counter()
        exact = solve_tour(d, 0, n - 1, TourParams(solver="exact"))
        te = time.perf_counter() - t0
        lk, tl = lkh_open(d, 0, n - 1)
        print(f"exact n={n:3d}: {te * 1e3:7.1f} ms, length {exact.length:.0f}, LKH-3 {lk:.0f} ({tl * 1e3:.1f} ms)")
    print(f"\n{'instance':>14} {'LKH-3':>10} {'LKH s':>6} | {'default':>8} {'gap %':>6} {'s':>6} {'solver':>7} | "
          f"{'paper ACO':>9} {'gap %':>6} {'s':>6}")
    for kind in ("random", "clustered"):
        for n in (20, 50, 100, 200, 500):
            d = instance(kind, n, 1000 + n)
            lk, tl = lkh_open(d, 0, n - 1)
            t0 = time.perf_counter()
            ours = solve_tour(d, 0, n - 1)
            to = time.perf_counter() - t0
            aco_params = AcoParams(ants=0 if n <= 50 else 20)
            t0 = time.perf_counter()
            aco = solve_tour(d, 0, n - 1, TourParams(solver="aco", aco=aco_params))
            ta = time.perf_counter() - t0
            print(f"{kind + ' ' + str(n):>14} {lk:>10.0f} {tl:>6.2f} | {ours.length:>8.0f} {100 * (ours.length / lk - 1):>6.2f} "
                  f"{to:>6.2f} {ours.solver:>7} | {aco.length:>9.0f} {100 * (aco.length / lk - 1):>6.2f} {ta:>6.2f}")
    print("(paper ACO alone: its defaults, ants = n up to 50 points and 20 beyond; gaps against LKH-3's open path)")
    network()


def network() -> None:
    from common import side_for_cells

    from usvmission.charts.reader import read_chart
    from usvmission.grid.model import build_model
    from usvmission.routing.network import Point, build_network
    from usvmission.units import HexSide
    from usvmission.vessel import VesselProfile

    chart = read_chart(ROOT / "charts" / "demo")
    v = VesselProfile()
    probe = build_model(chart, v, HexSide(200, "m"))
    model = build_model(chart, v, HexSide(side_for_cells(probe.area, 1e6), "m"))
    rng = np.random.default_rng(4)
    cells = np.argwhere(model.env.navigable)
    pts = []
    while len(pts) < 20:
        r, c = cells[rng.integers(len(cells))]
        lon, lat = model.frame.to_lonlat(*model.grid.centre(r, c))
        pts.append(Point(f"p{len(pts)}", float(lat), float(lon)))
    build_network(model, pts[:3])
    print(f"\ncost network, 20 points, {model.grid.size} cells (demo chart):")
    for strategy in ("pairwise", "one_to_all"):
        t0 = time.perf_counter()
        net = build_network(model, pts, strategy=strategy)  # type: ignore[arg-type]
        total = time.perf_counter() - t0
        print(f"  {strategy:>10}: search {net.timings_s['search']:.2f} s, smoothing {net.timings_s['smooth']:.2f} s, "
              f"total {total:.2f} s")
    auto = build_network(model, pts)
    print(f"  auto picks {auto.strategy} for 20 points (crossover 100)")


if __name__ == "__main__":
    sys.exit(main())
