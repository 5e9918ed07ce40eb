"""
Two-point planning benchmark (issue 3).

1. The paper's Table 2 redone on the demo chart (start -> task point 4, 0.002 deg hex, 0.0032 deg squares),
   every row beside the paper's figures, plus the same pair on the real cells.
2. Smoothed length / exact shortest path at the same clearance (visibility graph over the buffered
   unnavigable polygons) for >= 20 pairs on real cells. Targets: mean <= 1.01, worst <= 1.05.
3. Search time per query at about 1e5, 1e6 and 1e7 cells on a real cell, with its ratio to networkx
   astar_path and scipy csgraph.dijkstra on the same graph, measured in the same run; where the grid gets
   landmarks (2e6-2e7 cells), the same size again without them, and the ratio.
   Targets: <= 30 ms per query at 1e6 cells, <= 0.2 s at 1e7 (issue 22).
4. ``first[=REV]``: the first query of a fresh process at 1e6 cells, here (with and without the kernel preload)
   and at commit REV (default 9cc3450, before the search slowed: issue 31, part 6), interleaved in one run, and
   the ratio of the search stages.
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
import shapely
from common import ROOT, cell, cpu_note, far_pairs, side_for_cells, timed

from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_model
from usvmission.routing.route import plan_route
from usvmission.routing.search import astar
from usvmission.routing.smooth import SmoothParams
from usvmission.units import HexSide, parse_hex_side
from usvmission.vessel import VesselProfile

PAPER = {  # Table 2: square A*, hex A*, square A* + smoothing, improved hex A*
    "grid side (deg)": ("0.0032", "0.002", "0.0032", "0.002"),
    "distance (nmi)": (14.05, 14.80, 13.47, 13.48),
    "waypoints": (63, 69, 20, 5),
    "traversed": (16853, 1809, 16853, 1809),
    "extended": (1413, 1037, 1413, 1037),
    "average": (11.93, 1.74, 11.93, 1.74),
    "time (s)": (11.81, 5.94, 12.02, 6.13),
    "potential hazards": (17, 0, 17, 0),
    "turning times": (14, 10, 12, 3),
}


def table_for(chart, start, goal, side: HexSide, title: str) -> object:  # type: ignore[no-untyped-def]
    """Every row of Table 2 for one pair: six of our columns beside the paper's four."""
    v = VesselProfile()
    models = {0: build_model(chart, v, side), 4: build_model(chart, v, side, square=4), 8: build_model(chart, v, side, square=8)}
    for sq, meth in ((0, "improved"), (4, "square4"), (8, "square8")):  # load kernels before timing
        plan_route(models[sq], start, goal, meth)
    cols = [
        ("sq4 A*", 4, "square4", False, False), ("sq8 A*", 8, "square8", False, False),
        ("hex A*", 0, "hex", False, False), ("sq8+smooth", 8, "square8", True, False),
        ("improved", 0, "improved", True, False), ("improved+", 0, "improved", True, True),
    ]
    results = {}
    for name, sq, method, smooth, ref in cols:
        best = None
        for _ in range(3):
            r = plan_route(models[sq], start, goal, method, smooth=smooth, smooth_params=SmoothParams(refine=ref))
            if best is None or r.metrics.computation_s < best.metrics.computation_s:
                best = r
        results[name] = (models[sq], best)
    print(f"\n== Table 2: {title} ==")
    head = "".join(f"{n:>12}" for n, *_ in cols)
    print(f"{'row':<20}{head}   | paper")
    unit = models[0].frame.unit
    rows = {
        "grid side (deg)": lambda m, r: f"{m.grid.side:.4f}" if unit == "deg" else f"{m.grid.side:.1f} m",
        "distance (nmi)": lambda m, r: f"{r.metrics.distance_nmi:.2f}",
        "waypoints": lambda m, r: str(r.metrics.waypoint_count),
        "traversed": lambda m, r: str(r.metrics.traversed),
        "extended": lambda m, r: str(r.metrics.extended),
        "average": lambda m, r: f"{r.metrics.average:.2f}",
        "time (s)": lambda m, r: f"{r.metrics.computation_s:.4f}",
        "potential hazards": lambda m, r: str(r.metrics.potential_hazards),
        "turning times": lambda m, r: str(r.metrics.turning_times),
    }
    for row, fn in rows.items():
        vals = "".join(f"{fn(m, r):>12}" for m, r in results.values())
        print(f"{row:<20}{vals}   | {'  '.join(str(x) for x in PAPER[row])}")
    return results


def table2() -> None:
    print("columns: ours [sq4 raw, sq8 raw, hex traditional raw, sq8 + paper smoothing, improved hex + paper smoothing,"
          " improved + our refinement] | paper [square, hex, square + smoothing, improved]")
    chart = read_chart(ROOT / "charts" / "demo")
    res = table_for(chart, (21.83, 112.663), (21.664787, 112.753098), parse_hex_side("0.002 deg"),
                    "demo chart, start (21.830 N 112.663 E) -> task point 4 (21.664787 N 112.753098 E)")
    m, r = res["improved"]  # type: ignore[index]
    print(f"(demo chart: {m.grid.size} hex cells; the paper used the real chart EA200001, so distances differ; "
          f"speed-up vs the paper's 6.13 s: {6.13 / r.metrics.computation_s:.0f}x)")
    for name in ("US5WA22M.000", "US5AK3MM.000", "GB5X01SW.000", "US5OH10M.000", "US4MD81M.000"):
        chart = read_chart(cell(name))
        probe = build_model(chart, VesselProfile(), HexSide(60, "m"))
        (a, b), = far_pairs(probe.env, 1, seed=5, min_frac=0.6)
        (alon, alat), (blon, blat) = (probe.frame.to_lonlat(*probe.grid.centre(*c)) for c in (a, b))
        table_for(chart, (float(alat), float(alon)), (float(blat), float(blon)), HexSide(40, "m"),
                  f"{name}, ({float(alat):.5f}, {float(alon):.5f}) -> ({float(blat):.5f}, {float(blon):.5f}), 40 m hex")


def exact_shortest(water: shapely.Geometry, p: np.ndarray, q: np.ndarray) -> tuple[float, int]:
    """Euclidean shortest path from p to q inside ``water``: visibility graph over reflex vertices + Dijkstra."""
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    dom = shapely.orient_polygons(water)
    rings = shapely.get_rings(shapely.get_parts(dom))
    verts = []
    for ring in rings:
        c = shapely.get_coordinates(ring)[:-1]
        if len(c) < 3:
            continue
        prev, nxt = np.roll(c, 1, axis=0), np.roll(c, -1, axis=0)
        cross = (c[:, 0] - prev[:, 0]) * (nxt[:, 1] - c[:, 1]) - (c[:, 1] - prev[:, 1]) * (nxt[:, 0] - c[:, 0])
        verts.append(c[cross < 0])
    nodes = np.vstack([p[None], q[None], *verts]) if verts else np.vstack([p[None], q[None]])
    n = len(nodes)
    i, j = np.triu_indices(n, 1)
    lines = shapely.linestrings(np.stack([nodes[i], nodes[j]], axis=1))
    shrunk = shapely.buffer(dom, 1e-6)
    shapely.prepare(shrunk)
    ok = shapely.covers(shrunk, lines)
    w = np.hypot(*(nodes[i[ok]] - nodes[j[ok]]).T)
    g = csr_matrix((np.concatenate([w, w]), (np.concatenate([i[ok], j[ok]]), np.concatenate([j[ok], i[ok]]))), shape=(n, n))
    d = dijkstra(g, indices=0)
    return float(d[1]), n


def optimality(side_m: float = 10.0) -> None:
    print(f"\n== smoothed length / exact shortest path at the same clearance (real cells, {side_m:g} m hex) ==")
    v = VesselProfile()
    ratios, paper_only = [], []
    rng = np.random.default_rng(1)
    names = [n for n in sys.argv[2:] if n.endswith(".000")] or \
        ["US5WA22M.000", "US5AK3MM.000", "GB5X01SW.000", "US5OH10M.000", "US4MD81M.000"]
    for name in names:
        chart = read_chart(cell(name))
        full = build_model(chart, v, HexSide(60, "m"))
        done = 0
        skipped: dict[str, int] = {}
        for a, b in far_pairs(full.env, 120, seed=int(rng.integers(1 << 30)), min_frac=0.02, max_apart=5000 / 90):
            if done >= 5:
                break
            (alon, alat), (blon, blat) = (full.frame.to_lonlat(*full.grid.centre(*c)) for c in (a, b))
            d = math.hypot(float(alon - blon) * math.cos(math.radians(float(alat))), float(alat - blat)) * 111e3
            if not 1500 < d < 5000:
                skipped["length"] = skipped.get("length", 0) + 1
                continue
            pad = 0.6 * d / 111e3
            box = (min(alon, blon) - pad / math.cos(math.radians(float(alat))), min(alat, blat) - pad,
                   max(alon, blon) + pad / math.cos(math.radians(float(alat))), max(alat, blat) + pad)
            try:
                m = build_model(chart, v, HexSide(side_m, "m"), tuple(float(x) for x in box))  # type: ignore[arg-type]
                r = plan_route(m, (float(alat), float(alon)), (float(blat), float(blon)))
                rp = plan_route(m, (float(alat), float(alon)), (float(blat), float(blon)), smooth_params=SmoothParams(refine=False))
            except Exception as exc:
                skipped[type(exc).__name__] = skipped.get(type(exc).__name__, 0) + 1
                continue
            p, q = r.xy[0], r.xy[-1]
            window = shapely.box(*shapely.bounds(m.area.coverage))
            water = shapely.intersection(m.area.water, shapely.buffer(window, -1.0))
            part = next((g for g in shapely.get_parts(water) if shapely.covers(g, shapely.Point(p))), None)
            if part is None or not shapely.covers(part, shapely.Point(q)):
                skipped["window"] = skipped.get("window", 0) + 1
                continue
            t0 = time.perf_counter()
            best, nodes = exact_shortest(part, p, q)
            if not math.isfinite(best) or nodes > 2500:
                skipped["vis-graph"] = skipped.get("vis-graph", 0) + 1
                continue
            ours = float(np.hypot(*np.diff(r.xy, axis=0).T).sum())
            theirs = float(np.hypot(*np.diff(rp.xy, axis=0).T).sum())
            ratios.append(ours / best)
            paper_only.append(theirs / best)
            done += 1
            print(f"  {name} {d / 1000:5.2f} km  optimum {best:8.1f} m ({nodes} vis-graph nodes, {time.perf_counter() - t0:4.1f} s)"
                  f"  ours {ours / best:.4f}  paper smoothing only {theirs / best:.4f}")
        if done < 5:
            print(f"  {name}: {done} pairs; candidates skipped: {skipped}")
    r = np.array(ratios)
    pr = np.array(paper_only)
    print(f"pairs {len(r)}: ours mean {r.mean():.4f} worst {r.max():.4f} (targets mean <= 1.01, worst <= 1.05); "
          f"paper smoothing alone mean {pr.mean():.4f} worst {pr.max():.4f}")


def graph_of(env):  # type: ignore[no-untyped-def]
    """The same hex graph as an explicit list of directed arcs (u, v, D*w(v))."""
    from usvmission.grid.hexgrid import EVEN_ROW_NEIGHBOURS, ODD_ROW_NEIGHBOURS

    nrows, ncols = env.grid.shape
    idx = np.arange(nrows * ncols).reshape(nrows, ncols)
    w = env.cost_table[env.cost_class]
    us, vs, ws = [], [], []
    for parity, table in ((0, EVEN_ROW_NEIGHBOURS), (1, ODD_ROW_NEIGHBOURS)):
        rows = np.arange(parity, nrows, 2)
        for dr, dc in table:
            r2 = rows + dr
            okr = (r2 >= 0) & (r2 < nrows)
            rr, r2 = rows[okr], r2[okr]
            c = np.arange(ncols)
            c2 = c + dc
            okc = (c2 >= 0) & (c2 < ncols)
            src = idx[np.ix_(rr, c[okc])]
            dst = idx[np.ix_(r2, c2[okc])]
            good = env.navigable[np.ix_(rr, c[okc])] & env.navigable[np.ix_(r2, c2[okc])]
            us.append(src[good])
            vs.append(dst[good])
            ws.append(w[np.ix_(r2, c2[okc])][good])
    return np.concatenate(us), np.concatenate(vs), np.concatenate(ws)


SPEED_VESSEL = {"draft_m": 2.0, "hazard_clearance_m": 20.0}


def detour_pairs(k: int) -> list[tuple[tuple[float, float], tuple[float, float], float]]:
    """k pairs on US5WA22M whose path must go round land: (start, goal, path length / straight distance)."""
    chart = read_chart(cell("US5WA22M.000"))
    v = VesselProfile(**SPEED_VESSEL)  # type: ignore[arg-type]
    probe = build_model(chart, v, HexSide(40, "m"))
    out: list[tuple[tuple[float, float], tuple[float, float], float]] = []
    for a, b in far_pairs(probe.env, 400, seed=11, min_frac=0.3):
        (alon, alat), (blon, blat) = (probe.frame.to_lonlat(*probe.grid.centre(*c)) for c in (a, b))
        pa, pb = (float(alat), float(alon)), (float(blat), float(blon))
        try:
            r = plan_route(probe, pa, pb)
        except Exception:
            continue
        straight = float(np.hypot(*(r.xy[-1] - r.xy[0])))
        ratio = float(np.hypot(*np.diff(r.xy, axis=0).T).sum()) / straight
        if ratio >= 1.15:
            out.append((pa, pb, ratio))
        if len(out) == k:
            break
    return out


def speed_child(side_m: float, pairs_text: str, landmarks: bool = True) -> None:
    """One fresh process: build the model (without landmarks when told), the first query of the first pair, then
    every pair warm."""
    import json
    import resource

    import usvmission.grid.landmarks as landmark_module

    if not landmarks:
        landmark_module.MAX_CELLS = 0  # no grid gets them by default

    t0 = time.perf_counter()
    chart = read_chart(cell("US5WA22M.000"))
    model = build_model(chart, VesselProfile(**SPEED_VESSEL), HexSide(side_m, "m"),  # type: ignore[arg-type]
                        tuple(float(x) for x in shapely.bounds(chart.coverage())))  # type: ignore[arg-type]
    build_s = time.perf_counter() - t0
    pairs = json.loads(pairs_text)
    first = plan_route(model, tuple(pairs[0][0]), tuple(pairs[0][1]))
    marks = model.env.landmarks
    out = {"cells": model.grid.size, "build_s": build_s, "landmarks_s": model.timings_s.get("landmarks", 0.0),
           "landmarks": 0 if marks is None else int(marks.cells.size), "first_search": first.timings_s["search"],
           "first_smooth": first.timings_s["smooth"], "warm": [],
           "model_bytes_per_cell": model.env.model_bytes_per_cell}
    for a, b, _ in pairs:
        runs = [plan_route(model, tuple(a), tuple(b)) for _ in range(3)]
        out["warm"].append([min(r.timings_s["search"] for r in runs), min(r.timings_s["smooth"] for r in runs),
                            runs[0].search.extended])
    out["rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(out))


def _speed_row(side: float, use: list, landmarks: bool) -> dict:  # type: ignore[type-arg]
    """One table row of :func:`speed`: a fresh process per pair (its first query is the one a user meets)."""
    import json
    import subprocess

    firsts, warm_search, warm_smooth, expanded, info = [], [], [], [], {}
    for k in range(len(use)):
        order = use[k:] + use[:k]
        out = subprocess.run([sys.executable, __file__, "--speed-child", str(side), json.dumps(order),
                              "landmarks" if landmarks else "none"], capture_output=True, text=True, cwd=ROOT, check=True)
        info = json.loads(out.stdout.strip().splitlines()[-1])
        firsts.append(info["first_search"] + info["first_smooth"])
        warm_search.append(info["warm"][0][0])
        warm_smooth.append(info["warm"][0][1])
        expanded.append(info["warm"][0][2])
    print(f"{info['cells']:>11,d} {info['build_s']:>8.1f} {info['landmarks']:>3d} in {info['landmarks_s']:5.1f} s"
          f" {np.mean(firsts):>10.3f} (worst {max(firsts):.3f})"
          f" {np.mean(warm_search) * 1e3:>13.1f} ({max(warm_search) * 1e3:6.1f}) {np.mean(warm_smooth) * 1e3:>13.1f}"
          f" ({max(warm_smooth) * 1e3:6.1f}) {int(np.mean(expanded)):>9,d} {info['model_bytes_per_cell']:>12.1f}"
          f" {info['rss_mb']:>7.0f}")
    return {"landmarks": info["landmarks"], "first": float(np.mean(firsts)), "first_worst": max(firsts),
            "warm": float(np.mean(warm_search)), "warm_worst": max(warm_search)}


def speed(sizes: tuple[float, ...] = (1e6, 1e7, 1e8)) -> None:
    """Query time on pairs that must go round land, first (fresh process) and warm, 1e6 to 1e8 cells
    (``speed=1e7``: that size only)."""

    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    print(f"\n== route queries on US5WA22M, pairs that must go round land (draft 2 m, clearance 20 m), {cpu_note()} ==")
    pairs = detour_pairs(5)
    for a, b, ratio in pairs:
        print(f"  pair {a[0]:.5f},{a[1]:.5f} -> {b[0]:.5f},{b[1]:.5f}: path / straight line {ratio:.2f}")
    chart = read_chart(cell("US5WA22M.000"))
    v = VesselProfile(**SPEED_VESSEL)  # type: ignore[arg-type]
    probe = build_model(chart, v, HexSide(100, "m"), tuple(float(x) for x in shapely.bounds(chart.coverage())))  # type: ignore[arg-type]
    print(f"{'cells':>11} {'build s':>8} {'landmarks':>14} {'first search+smooth s':>22} {'warm search ms (worst)':>23} {'warm smooth ms (worst)':>23}"
          f" {'expanded':>9} {'B/cell model':>12} {'RSS MB':>7}")
    for n in sizes:
        side = side_for_cells(probe.area, n)
        use = pairs if n < 1e8 else pairs[:3]
        row = _speed_row(side, use, True)
        if row["landmarks"]:  # the same size without them, in this run: the baseline the landmark bound must beat
            base = _speed_row(side, use, False)
            print(f"  ratio without / with landmarks: first query mean {base['first'] / row['first']:.1f}x, worst "
                  f"{base['first_worst'] / row['first_worst']:.1f}x; warm search mean {base['warm'] / row['warm']:.1f}x,"
                  f" worst {base['warm_worst'] / row['warm_worst']:.1f}x")
    print("baselines in this process on the same graph and pairs (ratio: their time / ours, warm):")
    for n, tools in ((1e5, ("networkx", "scipy")), (1e6, ("scipy",))):
        m = build_model(chart, v, HexSide(side_for_cells(probe.area, n), "m"),
                        tuple(float(x) for x in shapely.bounds(chart.coverage())))  # type: ignore[arg-type]
        cells = [(m.cell_of_lonlat(a[1], a[0]), m.cell_of_lonlat(b[1], b[0])) for a, b, _ in pairs]
        cells = [(ca, cb) for ca, cb in cells if m.env.navigable[ca] and m.env.navigable[cb]]
        ours = np.median([timed(astar, m.env, ca, cb)[0] for ca, cb in cells])
        u, vv, w = graph_of(m.env)
        g = csr_matrix((w, (u, vv)), shape=(m.grid.size, m.grid.size))
        ncols = m.grid.ncols
        line = f"  {m.grid.size:>9,d} cells: guided A* {ours * 1e3:.2f} ms"
        if "scipy" in tools:
            t_sp = np.median([timed(lambda: dijkstra(g, indices=ca[0] * ncols + ca[1]), repeat=1)[0] for ca, _ in cells[:3]])
            line += f"; scipy csgraph.dijkstra {t_sp * 1e3:.1f} ms ({t_sp / ours:.0f}x)"
        if "networkx" in tools:
            import networkx as nx

            from usvmission.grid.hexgrid import offset_distance

            G = nx.DiGraph()
            G.add_weighted_edges_from(zip(u.tolist(), vv.tolist(), w.tolist()))

            def h(x: int, y: int) -> float:
                return float(offset_distance(x // ncols, x % ncols, y // ncols, y % ncols))

            t_nx = np.median([timed(lambda: nx.astar_path(G, ca[0] * ncols + ca[1], cb[0] * ncols + cb[1], heuristic=h),
                                    repeat=1)[0] for ca, cb in cells[:3]])
            line += f"; networkx astar_path {t_nx * 1e3:.1f} ms ({t_nx / ours:.0f}x)"
        print(line)
    print("targets (issue 17): first search + smoothing <= 0.2 s at 1e7; 1e8 within 3 GB and 30 s; <= 16 B/cell")


#: One fresh process of :func:`first_query`: the package at argv[1] first on the path, then the chart read, the
#: model built (1e6 cells) and one query: its search and smoothing stages, and the wall time of the three.
FIRST_CHILD = """
import json, sys, time
sys.path.insert(0, sys.argv[1])
t0 = time.perf_counter()
import shapely
from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_model
from usvmission.routing.route import plan_route
from usvmission.units import HexSide
from usvmission.vessel import VesselProfile
if sys.argv[4] == "no-preload":
    import usvmission.kernels
    usvmission.kernels._started.update(usvmission.kernels.QUERY_KERNELS)
chart = read_chart(sys.argv[2])
model = build_model(chart, VesselProfile(draft_m=2.0, hazard_clearance_m=20.0), HexSide(float(sys.argv[3]), "m"),
                    tuple(float(x) for x in shapely.bounds(chart.coverage())))
a, b = json.loads(sys.argv[5])
r = plan_route(model, tuple(a), tuple(b))
print(json.dumps({"search": r.timings_s["search"], "smooth": r.timings_s["smooth"], "extended": r.search.extended,
                  "wall": time.perf_counter() - t0, "cells": model.grid.size}))
"""

#: The commit the first query is compared with: before the fence-bytes work (issue 31, part 6).
FIRST_BASELINE = "9cc3450"


def first_query(against: str = FIRST_BASELINE, rounds: int = 3) -> None:
    """
    The first query of a fresh process at 1e6 cells (the US5WA22M pairs that go round land), here and at commit
    ``against`` (a git worktree of it), interleaved in this run: per pair and round one process each, so the
    machine's load falls on both alike. Also here without the kernel preload, to show what it buys.
    """
    import json
    import subprocess
    import tempfile

    print(f"\n== first query of a fresh process, 1e6 cells on US5WA22M, here and at {against}, {cpu_note()} ==")
    pairs = detour_pairs(5)
    chart = read_chart(cell("US5WA22M.000"))
    probe = build_model(chart, VesselProfile(**SPEED_VESSEL), HexSide(100, "m"),  # type: ignore[arg-type]
                        tuple(float(x) for x in shapely.bounds(chart.coverage())))  # type: ignore[arg-type]
    side = side_for_cells(probe.area, 1e6)
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "baseline"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(tree), against], cwd=ROOT, check=True)
        try:
            runs: dict[str, list[dict[str, float]]] = {"here": [], "here, no preload": [], against: []}
            trees = {"here": (ROOT, "preload"), "here, no preload": (ROOT, "no-preload"), against: (tree, "preload")}

            def child(root: Path, mode: str, a: object, b: object) -> dict[str, float]:
                out = subprocess.run([sys.executable, "-c", FIRST_CHILD, str(root), str(cell("US5WA22M.000")),
                                      str(side), mode, json.dumps([a, b])], capture_output=True, text=True, cwd=tmp,
                                     check=True)
                return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]

            for root, mode in trees.values():  # untimed: compiles the kernels into each tree's numba cache
                child(root, mode, pairs[0][0], pairs[0][1])
            for _ in range(rounds):
                for a, b, _ in pairs:
                    for name, (root, mode) in trees.items():
                        runs[name].append(child(root, mode, a, b))
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, check=False)
    print(f"{runs['here'][0]['cells']:,d} cells, {len(pairs)} pairs x {rounds} rounds, one fresh process each")
    print(f"{'':>18} {'search ms mean (worst)':>24} {'smooth ms mean (worst)':>24} {'expanded':>9}"
          f" {'read+build+query s':>19}")
    for name, rs in runs.items():
        se, sm, wall = (np.array([r[k] for r in rs]) for k in ("search", "smooth", "wall"))
        print(f"{name:>18} {se.mean() * 1e3:>15.1f} ({se.max() * 1e3:5.1f}) {sm.mean() * 1e3:>15.1f} ({sm.max() * 1e3:5.1f})"
              f" {int(np.mean([r['extended'] for r in rs])):>9,d} {wall.mean():>10.2f} ({wall.max():.2f})")
    here, old, bare = (np.array([r["search"] for r in runs[k]]) for k in ("here", against, "here, no preload"))
    print(f"ratio of the search stage, {against} / here: mean {old.mean() / here.mean():.2f}x, worst "
          f"{old.max() / here.max():.2f}x; without the preload / with it: mean {bare.mean() / here.mean():.2f}x, "
          f"worst {bare.max() / here.max():.2f}x (goal: 30 ms at 1e6 cells, issue 22)")


def previous_smooth_paper(checker, pts, weights):  # type: ignore[no-untyped-def]
    """The paper's greedy as the previous release ran it: a Python loop, one segment test per step."""
    n = len(pts)
    if n <= 2:
        return np.arange(n, dtype=np.int64)
    keep, a, j = [0], 0, 2
    while j < n:
        if checker.ok(pts[a], pts[j], float(weights[a : j + 1].max())):
            j += 1
            continue
        a = j - 1
        keep.append(a)
        j = a + 2
    keep.append(n - 1)
    return np.asarray(keep, dtype=np.int64)


def plan22() -> None:
    """The 22-point plan of issue 17 on US5WA22M at about 1e6 and 1e7 cells: network search, smoothing, pictures."""
    import tempfile

    from usvmission.output.report import write_plan_outputs
    from usvmission.planner import plan
    from usvmission.routing.network import Point, build_network
    from usvmission.spec import MissionSpec

    print(f"\n== 22-point plan on US5WA22M (draft 2 m, clearance 20 m, default area policy), {cpu_note()} ==")
    path = cell("US5WA22M.000")
    chart = read_chart(path)
    vessel = VesselProfile(draft_m=2.0, hazard_clearance_m=20.0)
    probe = build_model(chart, vessel, HexSide(60, "m"))
    pairs = far_pairs(probe.env, 11, seed=5, min_frac=0.3)
    cells = [c for pair in pairs for c in pair]
    pts = []
    for k, (r, c) in enumerate(cells):
        lon, lat = probe.frame.to_lonlat(*probe.grid.centre(r, c))
        pts.append(Point(f"p{k}", float(lat), float(lon)))
    box = tuple(float(v) for v in shapely.bounds(chart.coverage()))
    print("(smooth: every leg smoothed, refined, its turns and metrics; 'previous' runs the paper's greedy as a Python loop"
          " testing every touched cell, in the same run)")
    print(f"{'cells':>10} {'search s':>9} {'smooth s':>9} {'previous s':>11} {'ratio':>6} {'pictures s':>11} {'legs':>5} {'nmi':>7}")
    for n in (1e6, 1e7):
        side = side_for_cells(probe.area, n)
        spec = MissionSpec("plan22", (path,), vessel, HexSide(side, "m"), pts[0], pts[-1], tuple(pts[1:-1]), bbox=box)  # type: ignore[arg-type]
        result = plan(spec, chart=chart)
        net = result.network.timings_s
        env = result.model.env
        import usvmission.routing.route as route_module

        new_smooth = route_module.smooth_paper
        runs, blocks = env.clear_runs, env.clear_blocks
        env.__dict__["clear_runs"] = np.zeros_like(runs)  # the previous test: every touched cell tested
        env.__dict__["clear_blocks"] = np.zeros_like(blocks)
        route_module.smooth_paper = previous_smooth_paper  # type: ignore[assignment]
        try:
            old = build_network(result.model, list(spec.points)).timings_s
        finally:
            route_module.smooth_paper = new_smooth
            env.__dict__["clear_runs"], env.__dict__["clear_blocks"] = runs, blocks
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            write_plan_outputs(result, tmp)
            pictures = time.perf_counter() - t0
        print(f"{result.model.grid.size:>10} {net['search']:>9.2f} {net['smooth']:>9.2f} {old['smooth']:>11.2f} "
              f"{old['smooth'] / net['smooth']:>5.1f}x {pictures:>11.2f} {len(result.network.routes):>5} {result.route.distance_nmi:>7.2f}")
    print("targets: the 1e7 network in <= 3 s, its pictures in <= 5 s")


def harbour() -> None:
    """
    Points where boats start and end (issue 22): inside Commencement Bay's waterways and beside its piers, each
    keeping the 20 m clearance by the chart while its 50 m cell (the default hex side) touches unnavigable water.
    How many pairs the grid alone plans, how many the planner plans (anchors and the exact corridor), the time
    per query of each (the ratio is against the grid-only search in the same run), and every route checked.
    """
    from usvmission.errors import NoPathError
    from usvmission.routing.check import check_route

    print(f"\n== harbour points at the default 50 m hex side on US5WA22M (draft 2 m, clearance 20 m), {cpu_note()} ==")
    chart = read_chart(cell("US5WA22M.000"))
    vessel = VesselProfile(draft_m=2.0, hazard_clearance_m=20.0)
    model = build_model(chart, vessel, parse_hex_side("50 m"), (-122.45, 47.24, -122.36, 47.30))
    exact = model.exact
    rng = np.random.default_rng(22)
    w, s_, e, n = shapely.bounds(model.area.water)
    big = int(np.argmax(shapely.area(exact.parts)))
    pts = []
    while len(pts) < 60:
        p = np.array([rng.uniform(w, e), rng.uniform(s_, n)])
        r, c = (int(v) for v in model.grid.cell_of(p[0], p[1]))
        if model.grid.contains(r, c) and not model.env.navigable[r, c] and exact.point_ok(p) and exact.part_of(p) == big:
            pts.append(p)
    grid_ok = planned = clean = corridors = 0
    grid_s, plan_s = [], []
    for a, b in zip(pts[::2], pts[1::2]):
        (la, lo_a), (lb, lo_b) = [tuple(reversed([float(v) for v in model.frame.to_lonlat(*q)])) for q in (a, b)]
        ra, ca = (int(v) for v in model.grid.cell_of(*a))
        rb, cb = (int(v) for v in model.grid.cell_of(*b))
        t0 = time.perf_counter()
        near = [model.grid.neighbours(ra, ca), model.grid.neighbours(rb, cb)]  # what the old planner could do at best:
        starts = [x for x in near[0] if model.grid.contains(*x) and model.env.navigable[x]]  # a neighbouring cell
        goals = [x for x in near[1] if model.grid.contains(*x) and model.env.navigable[x]]
        try:
            if starts and goals:
                astar(model.env, starts[0], goals[0])
                grid_ok += 1
        except NoPathError:
            pass
        grid_s.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        route = plan_route(model, (la, lo_a), (lb, lo_b))
        plan_s.append(time.perf_counter() - t0)
        planned += 1
        corridors += route.corridor
        clean += not check_route(chart, vessel, route.waypoints_latlon, area=model.area).alarms
    print(f"{len(plan_s)} pairs: the grid alone joins {grid_ok} (even from a neighbouring navigable cell), the planner "
          f"{planned} ({corridors} by the exact corridor), {clean} pass `check` with no alarm")
    print(f"time per query: grid {np.mean(grid_s) * 1e3:.1f} ms mean; planner {np.mean(plan_s) * 1e3:.1f} ms mean, "
          f"{max(plan_s) * 1e3:.1f} ms worst ({np.mean(plan_s) / max(np.mean(grid_s), 1e-9):.1f}x the grid's)")


def commands() -> None:
    """
    `usvmission route` as a user runs it, a fresh process each time, on harbour cells: the first run with an empty
    cache folder (charts read, model built), then the same command again (the answer kept in the cache), the same
    points with another search method on the same grid (the chart and the model loaded from the cache, a new
    search), and with --no-cache; whole-command wall time, mean and worst over the pairs.
    """
    import os
    import subprocess
    import tempfile

    print(f"\n== `usvmission route` as a whole command, fresh process each, draft 2 m, clearance 20 m, {cpu_note()} ==")
    cases = [("US5WA22M.000", (47.2725, -122.4500), (47.2890, -122.4380)),
             ("US5WA22M.000", (47.3100, -122.5200), (47.2800, -122.4700)),
             ("US5MD1MC.000", (38.935, -76.445), (38.955, -76.440)),
             ("US5OH10M.000", (41.65723, -82.81493), (41.66163, -82.81216)),
             ("US5AK3MM.000", (56.0620, -132.4800), (56.0740, -132.4700))]
    rows: dict[str, list[float]] = {"cold": [], "warm": [], "new search": [], "no cache": []}
    with tempfile.TemporaryDirectory() as tmp:
        for k, (name, a, b) in enumerate(cases):
            base = [sys.executable, "-m", "usvmission", "route", str(cell(name)), "--from", f"{a[0]},{a[1]}",
                    "--to", f"{b[0]},{b[1]}", "--draft-m", "2", "--hazard-clearance-m", "20", "--json"]
            env = {**os.environ, "USVMISSION_CACHE_DIR": os.path.join(tmp, f"c{k}")}
            for label, extra in (("cold", []), ("warm", []), ("new search", ["--method", "improved"]),
                                 ("no cache", ["--no-cache"])):
                t0 = time.perf_counter()
                run = subprocess.run(base + extra, capture_output=True, text=True, env=env)
                rows[label].append(time.perf_counter() - t0)
                if run.returncode != 0:
                    print(f"  {name} {a} -> {b}: {run.stderr.strip().splitlines()[-1]}")
    for label, times in rows.items():
        print(f"{label:>10}: mean {np.mean(times):.2f} s, worst {max(times):.2f} s over {len(times)} routes")
    print(f"warm / cold: {np.mean(rows['warm']) / np.mean(rows['cold']):.2f}; targets (issue 22): warm <= 1 s (bar 3 s), "
          "a first query on a harbour cell <= 5 s")


def penalised() -> None:
    """
    A route wholly inside an avoided area (US4MD81M, the Naval Research Laboratory's military and entry-restricted
    areas, x10), beside its twin with those areas allowed, at 15 m cells; and the same search without the
    penalty-depth heuristic (the plain distance bound), in the same process. Search time only (model built once).
    """
    import argparse

    import usvmission.routing.search as search_module
    from usvmission.cli.common import policy_from_args
    from usvmission.grid.model import build_for_points

    print(f"\n== a route inside an avoided region, US4MD81M, 15 m cells, {cpu_note()} ==")
    chart = read_chart(cell("US4MD81M.000"))
    vessel = VesselProfile(draft_m=2.0, hazard_clearance_m=20.0)
    pairs = [((38.62, -76.47), (38.72, -76.44), None), ((38.63, -76.50), (38.70, -76.46), None),
             ((38.60, -76.44), (38.73, -76.45), None),
             ((38.635, -76.47), (38.695, -76.455), (-76.48, 38.63, -76.45, 38.70))]  # the box wholly inside the area
    print("(pairs 0-2: the grid round the points reaches water outside the area, so the best path leaves it; pair 3: "
          "every navigable cell is avoided, as when one area covers a whole sound)")
    print(f"{'pair':>4} {'cells':>8} {'allowed s':>10} {'avoided s':>10} {'ratio':>6} {'plain-bound s':>14} {'ratio':>6}")
    for k, (a, b, box) in enumerate(pairs):
        times = {}
        for name, areas in (("allowed", ["military=allow", "entry_restricted=allow"]), ("avoided", [])):
            policy = policy_from_args(argparse.Namespace(area=areas))
            model, _ = build_for_points(chart, vessel, parse_hex_side("15 m"), [a, b], lambda m: None, box, policy=policy)
            s_cell, g_cell = model.check_point("a", *a), model.check_point("b", *b)
            _ = model.env.penalty_depth
            times[name] = timed(astar, model.env, s_cell, g_cell)[0]
            if name == "avoided":
                real = search_module._needs_depth
                search_module._needs_depth = lambda *a: False  # type: ignore[assignment]
                try:
                    times["plain"] = timed(astar, model.env, s_cell, g_cell)[0]
                finally:
                    search_module._needs_depth = real
        print(f"{k:>4} {model.grid.size:>8} {times['allowed']:>10.3f} {times['avoided']:>10.3f} "
              f"{times['avoided'] / times['allowed']:>5.1f}x {times['plain']:>14.3f} {times['plain'] / times['allowed']:>5.1f}x")
    print("target (issue 22): avoided <= 2x allowed")


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--speed-child":
        speed_child(float(sys.argv[2]), sys.argv[3], sys.argv[4] != "none")
        sys.exit(0)
    parts = [a for a in sys.argv[1:] if not a.endswith(".000")] or ["table2", "optimality", "speed"]
    for part in parts:
        if part.startswith("optimality="):
            optimality(float(part.split("=")[1]))
            continue
        if part.startswith("first"):
            first_query(*part.split("=")[1:])
            continue
        if part.startswith("speed="):
            speed(tuple(float(v) for v in part.split("=")[1].split(",")))
            continue
        {"table2": table2, "optimality": optimality, "speed": speed, "plan22": plan22, "harbour": harbour,
         "penalised": penalised, "commands": commands}[part]()
