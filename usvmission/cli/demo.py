"""Command-line handler of ``demo``: plan a spec, write its files, fly it on the simulated boat, summarise."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path
from typing import Any


def cmd_demo(args: argparse.Namespace) -> int:
    """The whole chain on a spec: plan, write files, fly it on the simulated boat, summarise."""
    from usvmission.atomic import write_text
    from usvmission.cli.progress import bar_callback, compile_notice
    from usvmission.mission.files import (
        build_mission,
        mission_params,
        write_mission_files,
    )
    from usvmission.mission.formats.geojson import mission_features
    from usvmission.output.report import write_plan_outputs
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
    mission, _ = build_mission(result)
    out = Path(args.output) if args.output else Path("out") / spec.name
    from usvmission.atomic import file_set

    with file_set(out) as stage:  # the planned set replaces the old one together
        staged = write_plan_outputs(result, stage, mission_features(mission))
        staged.update(write_mission_files(mission, stage / spec.name, ("plan", "waypoints"),
                                          fence_storage_bytes=mission_params(spec).fence_storage_bytes))
    files = {k: out / p.name for k, p in staged.items()}
    t1 = time.perf_counter()
    print(f"planned {spec.name}: {' > '.join(result.order_names)}, {result.route.distance_nmi:.2f} nmi "
          f"({t1 - t0:.1f} s); wrote {', '.join(str(p) for p in files.values())}", flush=True)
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
