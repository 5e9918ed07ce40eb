"""
Issue 33, part 3, against the real autopilot: three ArduPilot Rover 4.6.2 SITL motorboats (their own ``-I`` and
SYSID_THISMAV 1-3) on one UDP link, as through one multipoint radio, behind one `usvmission bridge`
(:mod:`tests.sim.fleet_flight`). `plan missions/fleet.toml` shares the demo survey among them; each boat's file is
uploaded through the bridge with ``--sysid``, a `monitor` follows each, the three are started together and fly to the
end.

What is checked is what the plan promised: every position each boat reported lies in the chart's own water (off
LNDARE, in DEPARE deep enough), no two boats came nearer than the separation at one time, the bridge's chart and
corridor watch of each boat said nothing, MAVProxy behind the bridge saw every boat, and each boat's flight took
about its planned time (the makespan against
the same survey on one boat is ``bench/bench_fleet_sitl.py``'s).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import ROOT, ardurover
from tests.sim.fleet_flight import Boat, fly
from tests.sim.test_ardupilot import _assert_in_charted_water

pytestmark = [pytest.mark.sitl, pytest.mark.ardupilot]

SPEEDUP = 5.0
SPEC = ROOT / "missions" / "fleet.toml"


def test_three_sitl_boats_on_one_link_fly_a_shared_survey_apart_in_charted_water(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    ardurover()
    from usvmission.cli.main import main
    from usvmission.mission.formats.qgc_plan import read_plan
    from usvmission.mission.mavenums import MavCmd
    from usvmission.spec import load_spec
    from usvmission.vehicle.router import BRIDGE_COMPONENT, MAV_SEVERITY_WARNING

    out = tmp_path / "fleet"
    assert main(["plan", str(SPEC), "-o", str(out), "--json"]) == 0
    planned = json.loads(capsys.readouterr().out)["fleet"]
    boats = [Boat(b.name, b.sysid or 0, b.lat_deg, b.lon_deg, out / f"fleet-{b.name}.plan") for b in load_spec(SPEC).boats]
    assert [b.sysid for b in boats] == [1, 2, 3]
    assert any(b["wait_s"] > 0 for b in planned["boats"])  # a boat holds at its start: the wait is flown too

    flight = fly(boats, tmp_path, SPEEDUP, mavproxy=True)
    assert not flight.failures, flight.failures
    sysids = [b.sysid for b in boats]
    assert {r[0] for r in flight.recorder.rows} == set(sysids)
    for s in sysids:  # every position of every boat in the chart's own water
        _assert_in_charted_water(flight.track(s))
    near, (a, b, wall_s) = flight.nearest_m(sysids)
    flown = {bt.name: flight.flown_s(bt.sysid) for bt in boats}
    with capsys.disabled():
        for note in flight.notes:
            print(f"\n{note}")
        print(f"\nfleet on three SITL boats through one bridge: nearest approach flown {near:.1f} m (boats {a} and {b}, "
              f"{wall_s * SPEEDUP:.0f} s in), planned {planned['nearest_approach_m']} m, separation "
              f"{planned['separation_m']} m; makespan planned {planned['makespan_s']:.0f} s, flown "
              + ", ".join(f"{n} {t:.0f} s" for n, t in flown.items()))
    assert near >= planned["separation_m"], (near, a, b)
    for p in planned["boats"]:  # each flew its share in about its planned time, its wait at the start included
        assert flown[p["name"]] == pytest.approx(p["duration_s"] + p["wait_s"], rel=0.15), (p["name"], flown)
    # the ETA the .plan gives each waypoint (issue 34) against when the boat passed it
    drift = []
    for bt in boats:
        mission = read_plan(bt.plan)
        etas, passed = mission.etas(), flight.passed_s(bt.sysid)
        assert etas is not None
        drift += [passed[k] - etas[k] for k, it in enumerate(mission.items) if k in passed
                  and it.command == MavCmd.NAV_WAYPOINT and it.param1 == 0]
    with capsys.disabled():
        print(f"waypoints passed against their planned ETAs: {len(drift)} waypoints, mean {np.mean(drift):+.0f} s, "
              f"earliest {min(drift):+.0f} s, latest {max(drift):+.0f} s")
    assert len(drift) > 20 and max(abs(d) for d in drift) <= 60.0
    warned = [t for t in flight.recorder.texts if t[1] == BRIDGE_COMPONENT and t[2] <= MAV_SEVERITY_WARNING]
    assert not warned, warned  # the bridge's chart and corridor watch of each boat said nothing
    assert "lost" not in flight.bridge_err, flight.bridge_err[-2000:]
    for s in sysids:  # MAVProxy, a second ground station behind the bridge, saw every boat
        assert f"Detected vehicle {s}:1" in flight.mavproxy_text, flight.mavproxy_text[-2000:]
