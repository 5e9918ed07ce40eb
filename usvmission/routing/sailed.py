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

import numpy as np
import numpy.typing as npt

from usvmission.sim.boat import BoatParams, BoatState, line_target, step, wrap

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
    track ends at the last waypoint's arrived radius.
    """
    pts = np.asarray(xy, dtype=np.float64)
    if len(pts) < 2:
        return pts.copy(), np.ones(len(pts), dtype=np.int64)
    p = params
    boat = BoatParams(min_turn_radius_m=p.turn_radius_m, min_turn_rate_dps=0.0, max_speed_mps=p.speed_mps)
    (x0, y0), (x1, y1) = pts[0], pts[1]
    state = BoatState(float(x0), float(y0), math.atan2(y1 - y0, x1 - x0), p.speed_mps)
    out, legs = [(float(x0), float(y0))], [1]
    leg = 1
    lookahead = max(2.0 * p.speed_mps, p.arrived_radius_m, 5.0)
    for _ in range(max_steps):
        (ax, ay), (bx, by) = pts[leg - 1], pts[leg]
        px, py = state.x_m, state.y_m
        along = (px - bx) * (bx - ax) + (py - by) * (by - ay)
        if math.hypot(bx - px, by - py) <= p.arrived_radius_m or along >= 0 or (bx, by) == (ax, ay):
            # reached, passed, or a waypoint given twice (a leg of no length has no heading to sail)
            if leg == len(pts) - 1:
                break
            leg += 1
            continue
        settled = _settled(state, float(ax), float(ay), float(bx), float(by), p.speed_mps)
        if settled > 0:  # on the leg at speed, far from its end: straight on to where the next turn may begin
            ux, uy = (bx - ax) / math.hypot(bx - ax, by - ay), (by - ay) / math.hypot(bx - ax, by - ay)
            ahead = settled - (p.arrived_radius_m + 2 * lookahead + 3 * p.turn_radius_m)
            if ahead > 1.0:
                state = BoatState(px + ux * ahead, py + uy * ahead, state.heading_rad, state.speed_mps)
                out.append((state.x_m, state.y_m))
                legs.append(leg)
                continue
        tx, ty = line_target(px, py, float(ax), float(ay), float(bx), float(by), lookahead)
        want = math.atan2(ty - py, tx - px)
        err = abs(wrap(want - state.heading_rad))
        state = step(state, p.step_s, want, p.speed_mps * max(0.25, math.cos(min(err, math.pi / 2))), boat)
        out.append((state.x_m, state.y_m))
        legs.append(leg)
    return np.asarray(out, dtype=np.float64), np.asarray(legs, dtype=np.int64)


def _settled(state: BoatState, ax: float, ay: float, bx: float, by: float, speed_mps: float) -> float:
    """How far the waypoint b is when the boat is on leg a->b (within 5 cm), heading along it (within 0.3
    degrees) at cruise speed; 0 otherwise."""
    dx, dy = bx - ax, by - ay
    length = math.hypot(dx, dy)
    if length < 1e-9 or abs(state.speed_mps - speed_mps) > 1e-6:
        return 0.0
    cross = ((state.x_m - ax) * dy - (state.y_m - ay) * dx) / length
    if abs(cross) > 0.05 or abs(wrap(math.atan2(dy, dx) - state.heading_rad)) > math.radians(0.3):
        return 0.0
    return math.hypot(bx - state.x_m, by - state.y_m)
