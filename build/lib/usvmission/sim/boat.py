"""
A kinematic boat: position, heading and speed in a local metric frame.

Speed follows the commanded speed with a bounded acceleration; heading follows
the commanded heading with a bounded turn rate ``speed / min_turn_radius``
(never below ``min_turn_rate_dps``). Pure values, no I/O.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace


@dataclass(frozen=True)
class BoatParams:
    """Dynamics limits."""

    accel_mps2: float = 0.5
    min_turn_radius_m: float = 10.0
    min_turn_rate_dps: float = 3.0
    max_speed_mps: float = 6.0


@dataclass(frozen=True)
class BoatState:
    """Pose and speed; heading in radians, counter-clockwise from east."""

    x_m: float = 0.0
    y_m: float = 0.0
    heading_rad: float = math.pi / 2
    speed_mps: float = 0.0


def wrap(angle: float) -> float:
    """Angle to (-pi, pi]."""
    return (angle + math.pi) % (2 * math.pi) - math.pi


def step(state: BoatState, dt_s: float, want_heading: float, want_speed: float, p: BoatParams) -> BoatState:
    """Advance ``dt_s`` seconds toward a commanded heading and speed."""
    dv = max(-p.accel_mps2 * dt_s, min(p.accel_mps2 * dt_s, min(want_speed, p.max_speed_mps) - state.speed_mps))
    speed = max(0.0, state.speed_mps + dv)
    rate = max(math.radians(p.min_turn_rate_dps), speed / max(p.min_turn_radius_m, 1e-6))
    err = wrap(want_heading - state.heading_rad)
    turn = max(-rate * dt_s, min(rate * dt_s, err))
    heading = wrap(state.heading_rad + turn)
    mid = state.heading_rad + turn / 2
    return replace(state, x_m=state.x_m + speed * dt_s * math.cos(mid), y_m=state.y_m + speed * dt_s * math.sin(mid),
                   heading_rad=heading, speed_mps=speed)


def line_target(px: float, py: float, ax: float, ay: float, bx: float, by: float, lookahead_m: float) -> tuple[float, float]:
    """A point ``lookahead_m`` ahead of the boat's projection on leg a->b (capped at b)."""
    dx, dy = bx - ax, by - ay
    length = math.hypot(dx, dy)
    if length < 1e-9:
        return bx, by
    ux, uy = dx / length, dy / length
    along = (px - ax) * ux + (py - ay) * uy
    t = min(length, max(0.0, along) + lookahead_m)
    return ax + ux * t, ay + uy * t
