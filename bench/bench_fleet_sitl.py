"""
The fleet flown (issue 33 part 3): `missions/fleet.toml`'s survey flown on the real ArduPilot Rover 4.6.2 SITL by its
three boats through one `bridge` (:mod:`tests.sim.fleet_flight`), against the same survey flown by its first boat
alone, in the same process. Needs ``$ARDUROVER`` (``../shared/sitl/ardupilot-rover-4.6.2/bin/ardurover``).

Printed: each flight's planned and flown time (each boat's, on its own clock, from its mission's start to its
end), the flown makespan of three boats against one (the plan's ratio beside it), the nearest approach flown against
the separation, and the wall time of each flight (speed-up 10).
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
import time
from pathlib import Path

from common import ROOT, cpu_note

SPEEDUP = 10.0


def one_boat_spec(text: str) -> str:
    """The fleet spec with its first [[boat]] only."""
    head, *boats = re.split(r"(?m)^\[\[boat\]\]\n", text)
    last = boats[-1]
    tail = last[last.index("[[survey]]"):]
    return head + "[[boat]]\n" + boats[0].rstrip() + "\n\n" + tail


def main() -> None:
    if not os.environ.get("ARDUROVER"):
        sys.exit("bench_fleet_sitl needs ARDUROVER=.../ardupilot-rover-4.6.2/bin/ardurover")
    from tests.sim.fleet_flight import Boat, fly
    from usvmission.cli.main import main as cli
    from usvmission.spec import load_spec

    print(f"== the fleet survey flown on ArduPilot SITL: three boats against one, {cpu_note()} ==")
    work = Path(tempfile.mkdtemp(prefix="fleet-sitl-"))
    spec_text = (ROOT / "missions" / "fleet.toml").read_text()
    specs = {"three boats": ROOT / "missions" / "fleet.toml", "one boat": work / "one.toml"}
    (work / "one.toml").write_text(one_boat_spec(spec_text).replace('"../charts/demo"', f'"{ROOT / "charts" / "demo"}"')
                                   .replace('"survey-demo.geojson"', f'"{ROOT / "missions" / "survey-demo.geojson"}"'))
    result = {}
    for label, spec in specs.items():
        out = work / label.replace(" ", "-")
        report = out / "fleet.json"
        with open(os.devnull, "w") as quiet:
            old, sys.stdout = sys.stdout, quiet
            try:
                assert cli(["plan", str(spec), "-o", str(out)]) == 0
            finally:
                sys.stdout = old
        planned = json.loads(report.read_text())["fleet"]
        boats = [Boat(b.name, b.sysid or 1, b.lat_deg, b.lon_deg, out / f"fleet-{b.name}.plan")
                 for b in load_spec(spec).boats]
        t0 = time.perf_counter()
        flight = fly(boats, out, SPEEDUP, flight_timeout_s=1800)
        wall = time.perf_counter() - t0
        if flight.failures:
            sys.exit(f"{label}: {flight.failures}")
        flown = {b.name: flight.flown_s(b.sysid) for b in boats}
        near = flight.nearest_m([b.sysid for b in boats])[0] if len(boats) > 1 else float("nan")
        result[label] = (planned["makespan_s"], max(flown.values()))
        print(f"{label}: planned makespan {planned['makespan_s']:.0f} s, flown {max(flown.values()):.0f} s ("
              + ", ".join(f"{n} {t:.0f} s" for n, t in flown.items())
              + (f"); nearest approach flown {near:.1f} m, separation {planned['separation_m']:g} m" if len(boats) > 1
                 else ")")
              + f"; {wall:.0f} s wall")
    (p3, f3), (p1, f1) = result["three boats"], result["one boat"]
    print(f"makespan of three boats against one: flown {f3 / f1:.3f} (planned {p3 / p1:.3f}; ideal 0.333)")


if __name__ == "__main__":
    main()
