"""
One answer for one question (issue 30): ``usvmission plan`` on every spec in ``missions/`` and on task points
inside an entry-restricted area (US4MD81M's Naval Research Laboratory areas, where every worker of the cost
network asks for the penalty-depth field at once: 8 of 65 runs died with SIGSEGV before the fix), and
``usvmission route`` on each shared cell's bench pairs; each ``--runs`` times (default 20) in a fresh process, with
no cache. Counts the crashes (a signal, or any exit but 0) and the distinct answers (the .plan's bytes, the
route's distance), and prints the time per run, mean and worst.

    python bench/bench_crashes.py [--runs N] [--against REV]

``--against REV`` also plans the entry-restricted spec ``--runs`` times on commit REV (a git worktree of it, its
own numba cache), in the same run. Before the fix (2daa6c7, planned 30 times by hand) it died with SIGSEGV in 3.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, SHARED, cpu_note

NRL = ("US4MD81M.000", [("start", 38.640, -76.470), ("goal", 38.690, -76.455), ("a", 38.655, -76.462),
                        ("b", 38.675, -76.470), ("c", 38.665, -76.452), ("d", 38.685, -76.465),
                        ("e", 38.645, -76.458), ("f", 38.680, -76.452), ("g", 38.660, -76.472)])
#: The route bench's harbour pairs, one or two a cell (bench_route.py commands), plus the S-64 and Ohio cells.
PAIRS = [("US5WA22M.000", (47.2725, -122.4500), (47.2890, -122.4380)),
         ("US5WA22M.000", (47.3100, -122.5200), (47.2800, -122.4700)),
         ("US5MD1MC.000", (38.935, -76.445), (38.955, -76.440)),
         ("US5OH10M.000", (41.65723, -82.81493), (41.66163, -82.81216)),
         ("US5AK3MM.000", (56.0620, -132.4800), (56.0740, -132.4700)),
         ("US4MD81M.000", (38.96022, -76.45729), (38.98534, -76.40392)),
         ("GB5X01SW.000", (-32.54627, 60.92967), (-32.51746, 60.91114))]


def nrl_spec(folder: Path) -> Path:
    name, points = NRL
    text = f'name = "nrl"\ncharts = ["{SHARED / name}"]\n[vessel]\ndraft_m = 2.0\nhazard_clearance_m = 20\n'
    text += '[grid]\nhex_side = "15 m"\n'
    for label, lat, lon in points:
        text += (f"[{label}]\nlat = {lat}\nlon = {lon}\n" if label in ("start", "goal")
                 else f'[[task]]\nname = "{label}"\nlat = {lat}\nlon = {lon}\n')
    path = folder / "nrl.toml"
    path.write_text(text)
    return path


def run_many(label: str, cmd: list[str], answer, runs: int, cwd: Path = ROOT) -> None:  # type: ignore[no-untyped-def]
    crashes: list[str] = []
    answers: set[str] = set()
    times: list[float] = []
    for _ in range(runs):
        t0 = time.perf_counter()
        done = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=None)
        times.append(time.perf_counter() - t0)
        if done.returncode != 0:
            why = f"signal {-done.returncode}" if done.returncode < 0 else f"exit {done.returncode}"
            crashes.append(f"{why}: {(done.stderr.strip().splitlines() or [''])[-1][:120]}")
            continue
        answers.add(answer(done))
    print(f"{label:<44} {runs:>4} runs  {len(crashes):>3} crashes  {len(answers):>2} answer(s)  "
          f"{statistics.mean(times):6.2f} s mean  {max(times):6.2f} s worst")
    for c in crashes[:3]:
        print(f"    {c}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--against", metavar="REV", help="also plan the entry-restricted spec on this commit")
    args = ap.parse_args()
    print(f"== plan and route, each run a fresh process, no cache ({cpu_note()}) ==")
    tmp = Path(tempfile.mkdtemp())
    specs = sorted((ROOT / "missions").glob("*.toml"))
    if (SHARED / NRL[0]).exists():
        specs.append(nrl_spec(tmp))
    for spec in specs:
        out = tmp / spec.stem

        def plan_bytes(_: object, out: Path = out, name: str = spec.stem) -> str:
            return hashlib.sha256((out / f"{name}.plan").read_bytes()).hexdigest()

        run_many(f"plan {spec.name}", [sys.executable, "-m", "usvmission", "plan", str(spec), "-o", str(out),
                                       "--no-cache"], plan_bytes, args.runs)
    for name, a, b in PAIRS:
        if not (SHARED / name).exists():
            continue

        def distance(done: subprocess.CompletedProcess) -> str:  # type: ignore[type-arg]
            return f"{json.loads(done.stdout)['distance_nmi']:.6f}"

        run_many(f"route {name} {a} -> {b}", [sys.executable, "-m", "usvmission", "route", str(SHARED / name), "--from",
                                             f"{a[0]},{a[1]}", "--to", f"{b[0]},{b[1]}", "--json", "--no-cache"],
                 distance, args.runs)
    if args.against and (SHARED / NRL[0]).exists():
        tree = tmp / "baseline"
        subprocess.run(["git", "worktree", "add", "-q", "--detach", str(tree), args.against], cwd=ROOT, check=True)
        try:
            out = tmp / "baseline-out"
            run_many(f"plan nrl.toml at {args.against}", [sys.executable, "-m", "usvmission", "plan", str(nrl_spec(tmp)),
                                                          "-o", str(out), "--no-cache"],
                     lambda _: hashlib.sha256((out / "nrl.plan").read_bytes()).hexdigest(), args.runs, cwd=tree)
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tree)], cwd=ROOT, check=False)
    print("target (issue 30): 0 crashes, 1 answer each")


if __name__ == "__main__":
    main()
