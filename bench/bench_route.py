"""
Two-point planning benchmark (issue 3).

1. The paper's Table 2 redone on the demo chart (start -> task point 4, 0.002 deg hex, 0.0032 deg squares),
   every row beside the paper's figures, plus the same pair on the real cells.
2. Smoothed length / exact shortest path at the same clearance (visibility graph over the buffered
   unnavigable polygons) for >= 20 pairs on real cells. Targets: mean <= 1.01, worst <= 1.05.
3. Search time per query at about 1e5, 1e6 and 1e7 cells on a real cell, with its ratio to networkx
   astar_path and scipy csgraph.dijkstra on the same graph, measured in the same run.
   Targets: <= 30 ms per query at 1e6 cells, <= 0.3 s at 1e7.
"""

from __future__ import annotations

import math
import sys
import time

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
        for a, b in far_pairs(full.env, 120, seed=int(rng.integers(1 << 30)), min_frac=0.02):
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


def speed() -> None:
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    print(f"\n== search time per query on US5WA22M (far pairs, median of 5), {cpu_note()} ==")
    chart = read_chart(cell("US5WA22M.000"))
    v = VesselProfile(hazard_clearance_m=10)
    probe = build_model(chart, v, HexSide(100, "m"))
    print(f"{'cells':>10} {'guided ms':>10} {'improved ms':>12} {'hex h=D ms':>11} {'networkx ms':>12} {'ratio':>7} "
          f"{'scipy ms':>9} {'(+CSR s)':>9} {'ratio':>7}")
    for n in (1e5, 1e6, 1e7):
        side = side_for_cells(probe.area, n)
        m = build_model(chart, v, HexSide(side, "m"))
        pairs = far_pairs(m.env, 5, seed=2, min_frac=0.6)
        astar(m.env, *pairs[0])
        t_gui = np.median([timed(astar, m.env, a, b, "guided")[0] for a, b in pairs])
        t_imp = np.median([timed(astar, m.env, a, b, "improved")[0] for a, b in pairs])
        t_hex = np.median([timed(astar, m.env, a, b, "hex")[0] for a, b in pairs])
        nx_ms, nx_ratio, sp_ms, csr_s, sp_ratio = "skipped", "", "skipped", "", ""
        if m.grid.size <= 2e6:
            t0 = time.perf_counter()
            u, vv, w = graph_of(m.env)
            g = csr_matrix((w, (u, vv)), shape=(m.grid.size, m.grid.size))
            csr_s = f"{time.perf_counter() - t0:.2f}"
            a, b = pairs[0]
            src = a[0] * m.grid.ncols + a[1]
            t_sp, dist = timed(lambda: dijkstra(g, indices=src), repeat=1)
            ref = astar(m.env, a, b, "guided")
            assert abs(dist[b[0] * m.grid.ncols + b[1]] - ref.cost) < 1e-6 * ref.cost
            sp_ms, sp_ratio = f"{t_sp * 1e3:.1f}", f"{t_sp / t_gui:.1f}x"
        if m.grid.size <= 2e5:
            import networkx as nx

            u, vv, w = graph_of(m.env)
            G = nx.DiGraph()
            G.add_weighted_edges_from(zip(u.tolist(), vv.tolist(), w.tolist()))
            ncols = m.grid.ncols
            from usvmission.grid.hexgrid import offset_distance

            def h(x: int, y: int) -> float:
                return float(offset_distance(x // ncols, x % ncols, y // ncols, y % ncols))

            a, b = pairs[0]
            t_nx, _ = timed(lambda: nx.astar_path(G, a[0] * ncols + a[1], b[0] * ncols + b[1], heuristic=h), repeat=1)
            nx_ms, nx_ratio = f"{t_nx * 1e3:.1f}", f"{t_nx / t_gui:.0f}x"
        print(f"{m.grid.size:>10} {t_gui * 1e3:>10.2f} {t_imp * 1e3:>12.2f} {t_hex * 1e3:>11.2f} {nx_ms:>12} {nx_ratio:>7} "
              f"{sp_ms:>9} {csr_s:>9} {sp_ratio:>7}")
    print("targets: <= 30 ms per query at 1e6 cells, <= 0.3 s at 1e7 (ratios: their time / ours)")


if __name__ == "__main__":
    parts = [a for a in sys.argv[1:] if not a.endswith(".000")] or ["table2", "optimality", "speed"]
    for part in parts:
        if part.startswith("optimality="):
            optimality(float(part.split("=")[1]))
            continue
        {"table2": table2, "optimality": optimality, "speed": speed}[part]()
