"""
The path a boat sails through its waypoints, not the polyline between them (issue 32, part 1).

An autopilot does not turn on the waypoint: it switches to the next leg when it comes within the arrived radius
(ArduPilot's WP_RADIUS) or passes the waypoint, and turns no tighter than its turn radius, so a sharp corner is
overshot and a U-turn between close lines swings out beyond both. :func:`sailed_path` flies the waypoints with
the control law the project's simulated boat uses (:mod:`usvmission.sim.boat`: pure pursuit of a point ahead on
the leg, the turn rate bounded by speed over turn radius), so what ``check`` judges is what that boat sails;
``tests/sim/test_sailed_ardupilot.py`` measures how far ArduPilot Rover's own track lies from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from usvmission.sim.boat import BoatParams

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class SailParams:
    """
    How the vehicle flies its waypoints.

    Attributes
    ----------
    speed_mps
        Cruise speed through the water.
    turn_radius_m
        The tightest turn it makes at that speed.
    arrived_radius_m
        The distance from a waypoint at which it counts as reached and the next leg begins (WP_RADIUS).
    step_s
        The integration step.
    """

    speed_mps: float = 2.0
    turn_radius_m: float = 20.0
    arrived_radius_m: float = 10.0
    step_s: float = 0.25

    def __post_init__(self) -> None:
        for name in ("speed_mps", "arrived_radius_m", "step_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
        if not (math.isfinite(self.turn_radius_m) and self.turn_radius_m >= 0):  # 0: turns on the spot
            raise ValueError(f"turn_radius_m must be a finite number >= 0, got {self.turn_radius_m!r}")


def sailed_path(xy: FloatArray, params: SailParams = SailParams(), max_steps: int = 2_000_000) -> tuple[FloatArray,
                                                                                                       npt.NDArray[np.int64]]:
    """
    The track sailed through the waypoints ``xy`` (``(n, 2)`` metres) from the first, heading for the second at
    cruise speed; and for each track point the leg it belongs to (1 for the first leg, as ``check`` numbers them).

    The boat keeps to the leg a point ``max(2 v, arrived radius, 5 m)`` ahead of its projection, switches legs
    within the arrived radius of the waypoint or once past it, and turns at most at ``speed / turn radius``; the
    track ends at the last waypoint's arrived radius. Flown by :func:`sailed_kernel`, compiled: the survey
    planner sails every turn it tries.
    """
    pts = np.ascontiguousarray(xy, dtype=np.float64)
    if len(pts) < 2:
        return pts.copy(), np.ones(len(pts), dtype=np.int64)
    p = params
    out, legs = sailed_kernel(pts, p.speed_mps, p.turn_radius_m, p.arrived_radius_m, p.step_s, max_steps)
    return out, legs


#: The simulated boat's acceleration (:class:`usvmission.sim.boat.BoatParams`): a track starts at cruise speed,
#: so it only matters where the speed is cut in a sharp turn.
ACCEL_MPS2 = BoatParams().accel_mps2


@numba.njit(cache=True, nogil=True)
def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


@numba.njit(cache=True, nogil=True)
def sailed_kernel(pts: FloatArray, speed_mps: float, turn_radius_m: float, arrived_m: float, step_s: float,
                  max_steps: int) -> tuple[FloatArray, npt.NDArray[np.int64]]:
    """
    The loop of :func:`sailed_path`, compiled: :func:`usvmission.sim.boat.step` toward
    :func:`usvmission.sim.boat.line_target`, with the straight run along a leg the boat has settled on taken in
    one jump to where the next turn may begin.
    """
    n = pts.shape[0]
    cap = 1024
    out = np.empty((cap, 2))
    legs = np.empty(cap, dtype=np.int64)
    x, y = pts[0, 0], pts[0, 1]
    heading = math.atan2(pts[1, 1] - y, pts[1, 0] - x)
    speed = speed_mps
    out[0, 0], out[0, 1], legs[0] = x, y, 1
    m = 1
    leg = 1
    lookahead = max(2.0 * speed_mps, arrived_m, 5.0)
    radius = max(turn_radius_m, 1e-6)
    for _ in range(max_steps):
        ax, ay, bx, by = pts[leg - 1, 0], pts[leg - 1, 1], pts[leg, 0], pts[leg, 1]
        along = (x - bx) * (bx - ax) + (y - by) * (by - ay)
        if math.hypot(bx - x, by - y) <= arrived_m or along >= 0 or (bx == ax and by == ay):
            # reached, passed, or a waypoint given twice (a leg of no length has no heading to sail)
            if leg == n - 1:
                break
            leg += 1
            continue
        if m + 1 >= cap:
            cap *= 2
            grown = np.empty((cap, 2))
            grown[:m] = out[:m]
            out = grown
            grown_legs = np.empty(cap, dtype=np.int64)
            grown_legs[:m] = legs[:m]
            legs = grown_legs
        dx, dy = bx - ax, by - ay
        length = math.hypot(dx, dy)
        # settled: on the leg (within 5 cm), heading along it (within 0.3 degrees), at cruise speed
        if length >= 1e-9 and abs(speed - speed_mps) <= 1e-6:
            cross = ((x - ax) * dy - (y - ay) * dx) / length
            if abs(cross) <= 0.05 and abs(_wrap(math.atan2(dy, dx) - heading)) <= math.radians(0.3):
                ahead = math.hypot(bx - x, by - y) - (arrived_m + 2 * lookahead + 3 * turn_radius_m)
                if ahead > 1.0:
                    x += dx / length * ahead
                    y += dy / length * ahead
                    out[m, 0], out[m, 1], legs[m] = x, y, leg
                    m += 1
                    continue
        # the point ``lookahead`` ahead of the boat's projection on the leg, capped at its end
        if length < 1e-9:
            tx, ty = bx, by
        else:
            ux, uy = dx / length, dy / length
            t = min(length, max(0.0, (x - ax) * ux + (y - ay) * uy) + lookahead)
            tx, ty = ax + ux * t, ay + uy * t
        want = math.atan2(ty - y, tx - x)
        err = abs(_wrap(want - heading))
        want_speed = speed_mps * max(0.25, math.cos(min(err, math.pi / 2)))
        # one step of the boat (usvmission.sim.boat.step; no minimum turn rate, top speed the cruise speed)
        dv = max(-ACCEL_MPS2 * step_s, min(ACCEL_MPS2 * step_s, min(want_speed, speed_mps) - speed))
        speed = max(0.0, speed + dv)
        rate = max(0.0, speed / radius)
        turn = max(-rate * step_s, min(rate * step_s, _wrap(want - heading)))
        mid = heading + turn / 2
        heading = _wrap(heading + turn)
        x += speed * step_s * math.cos(mid)
        y += speed * step_s * math.sin(mid)
        out[m, 0], out[m, 1], legs[m] = x, y, leg
        m += 1
    return out[:m].copy(), legs[:m].copy()
