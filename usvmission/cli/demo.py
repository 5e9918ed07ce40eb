"""Command-line handler of ``demo``: plan a spec, write its files, fly it on the simulated boat, summarise."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any


def cmd_demo(args: argparse.Namespace) -> int:
    """The whole chain on a spec: plan, write files, fly it on the simulated boat, summarise."""
    from usvmission.atomic import write_text
    from usvmission.cli.plan import write_plan
    from usvmission.cli.progress import bar_callback, compile_notice
    from usvmission.output.track_geojson import track_geojson
    from usvmission.planner import plan
    from usvmission.sim.demo import fly
    from usvmission.spec import load_spec

    spec = load_spec(args.spec)
    compile_notice()
    t0 = time.perf_counter()
    update, close = bar_callback()
    try:
        result = plan(spec, progress=update)
    finally:
        close()
    out = Path(args.output) if args.output else Path("out") / spec.name
    report, missions = write_plan(result, out)  # as `plan` writes it
    mission = missions[0]
    if len(missions) > 1:
        print(f"note: the mission exceeds the item limit and is split into {len(missions)} missions; the demo flies the "
              "first (fly the others with upload, start and monitor)", file=sys.stderr)
    files = [Path(p) for p in report["files"].values()]
    t1 = time.perf_counter()
    print(f"planned {spec.name}: {' > '.join(result.order_names)}, {result.route.distance_nmi:.2f} nmi "
          f"({t1 - t0:.1f} s); wrote {', '.join(str(p) for p in files)}", flush=True)
    update, close = bar_callback()
    try:
        flight = fly(result, mission, speedup=args.speedup, lossy=args.lossy, timeout_s=args.timeout_s or 300.0,
                     progress=update)
    finally:
        close()
    write_text(out / f"{spec.name}_track.geojson", json.dumps(track_geojson(flight["track"])))
    order_ok = flight["visited_order"] == result.order_names[1:]
    print(f"flew it on the simulated boat (speed-up {args.speedup:g}{', lossy link' if args.lossy else ''}): "
          f"upload+verify {flight['upload_s']:.1f} s, {flight['sim_time_s'] / 60:.1f} min sim time in "
          f"{flight['wall_s']:.1f} s wall")
    print(f"visited {' > '.join(flight['visited_order'])} ({'as planned' if order_ok else 'NOT as planned'}); "
          f"ended {flight['goal_error_m']:.1f} m from the goal; groundings: {flight['groundings'] or 'none'}")
    return 0 if order_ok and not flight["groundings"] else 1


def add_commands(sub: Any) -> None:
    """Register the demo subcommand."""
    demo = sub.add_parser("demo", help="plan a spec, write its files and fly it on the simulated boat")
    demo.add_argument("spec", help="mission spec (TOML), e.g. missions/paper.toml")
    demo.add_argument("-o", "--output", metavar="DIR", help="output folder (default: out/NAME inside the working folder)")
    demo.add_argument("--speedup", type=float, default=100.0, help="simulated seconds per wall second (default 100)")
    demo.add_argument("--lossy", action="store_true", help="fly through a lossy UDP relay (20 %% loss)")
    demo.add_argument("--timeout-s", type=float, default=None, help="wall seconds allowed for the flight (default 300)")
    demo.set_defaults(handler=cmd_demo)
