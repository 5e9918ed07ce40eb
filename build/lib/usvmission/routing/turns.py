"""
Turn geometry at the waypoints (paper section 3.1.3, eq. 19, Figure 9).

At an interior waypoint B between legs A->B and B->C let ``phi`` be the angle
between the two legs at B (180 deg = straight on) and ``r_a`` the arrived
radius. The critical angle is eq. (19)::

    C_theta = 2 * arctan(min_turn_radius / r_a)

* case (a), *turning inside* (``phi >= C_theta``, a gentle turn): the arc is
  tangent to both legs where they cross the arrived circle, ``t = r_a`` from B,
  with radius ``R = r_a * tan(phi / 2) >= min_turn_radius``;
* case (b), *turning outside* (``phi < C_theta``, a sharp turn): the arc has
  the minimum radius, ``R = min_turn_radius``, and its tangent points lie
  outside the arrived circle, ``t = R / tan(phi / 2) > r_a``.

The centre lies on the bisector at ``sqrt(R**2 + t**2)`` from B. All lengths
are metres in a local metric frame. The tangent length is capped so that
neighbouring turns do not overlap; where the cap forces ``R`` below the
minimum the turn is marked not ``feasible``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from usvmission.vessel import VesselProfile

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Turn:
    """The turn at one interior waypoint, in metres of a local frame."""

    index: int
    case: Literal["inside", "outside"]
    direction: Literal["port", "starboard"]
    leg_angle_deg: float
    heading_change_deg: float
    critical_angle_deg: float
    arrived_radius_m: float
    turn_radius_m: float
    tangent_length_m: float
    centre_xy: tuple[float, float]
    entry_xy: tuple[float, float]
    exit_xy: tuple[float, float]
    feasible: bool

    def arc(self, tolerance_m: float) -> FloatArray:
        """Points along the arc, entry to exit, with chords within ``tolerance_m`` of the arc."""
        r = self.turn_radius_m
        cx, cy = self.centre_xy
        a0 = math.atan2(self.entry_xy[1] - cy, self.entry_xy[0] - cx)
        a1 = math.atan2(self.exit_xy[1] - cy, self.exit_xy[0] - cx)
        sweep = a1 - a0
        if self.direction == "port":  # counter-clockwise
            sweep = sweep % (2 * math.pi)
        else:
            sweep = -((-sweep) % (2 * math.pi))
        tol = min(max(tolerance_m, 1e-6), r)
        max_step = 2 * math.acos(1 - tol / r) if r > tol else math.pi / 2
        n = max(1, int(math.ceil(abs(sweep) / max_step)))
        ang = a0 + sweep * np.linspace(0.0, 1.0, n + 1)
        return np.column_stack([cx + r * np.cos(ang), cy + r * np.sin(ang)])


def critical_angle_rad(min_turn_radius_m: float, arrived_radius_m: float) -> float:
    """Eq. (19): ``C_theta = 2 arctan(min_turn_radius / arrived_radius)``."""
    if arrived_radius_m <= 0:
        return math.pi
    return 2.0 * math.atan(min_turn_radius_m / arrived_radius_m)


def turn_at(
    a: FloatArray, b: FloatArray, c: FloatArray, vessel: VesselProfile, index: int = 0,
    max_tangent_m: float = math.inf,
) -> Turn | None:
    """The turn at ``b`` between legs a->b and b->c (metres); None on a straight line."""
    u = b - a
    v = c - b
    lu, lv = float(np.hypot(*u)), float(np.hypot(*v))
    if lu == 0 or lv == 0:
        return None
    u, v = u / lu, v / lv
    cross = float(u[0] * v[1] - u[1] * v[0])
    dot = float(np.clip(u @ v, -1.0, 1.0))
    delta = math.atan2(abs(cross), dot)  # heading change
    if delta < 1e-9:
        return None
    phi = math.pi - delta  # angle between the legs at b
    ra = vessel.arrived_radius_m
    rmin = vessel.min_turn_radius_m
    crit = critical_angle_rad(rmin, ra)
    if phi >= crit:
        case: Literal["inside", "outside"] = "inside"
        t = ra
        r = ra * math.tan(phi / 2)
    else:
        case = "outside"
        r = rmin
        t = rmin / math.tan(phi / 2) if phi > 0 else math.inf
    feasible = True
    if t > max_tangent_m:
        t = max_tangent_m
        r = t * math.tan(phi / 2)
        feasible = r >= rmin - 1e-9
    bis = v - u
    bis /= float(np.hypot(*bis))
    centre = b + bis * math.hypot(r, t)
    entry = b - u * t
    exit_ = b + v * t
    return Turn(
        index=index, case=case, direction="port" if cross > 0 else "starboard",
        leg_angle_deg=math.degrees(phi), heading_change_deg=math.degrees(delta),
        critical_angle_deg=math.degrees(crit), arrived_radius_m=ra, turn_radius_m=r,
        tangent_length_m=t, centre_xy=(float(centre[0]), float(centre[1])),
        entry_xy=(float(entry[0]), float(entry[1])), exit_xy=(float(exit_[0]), float(exit_[1])),
        feasible=feasible,
    )


def turns_along(points_m: FloatArray, vessel: VesselProfile) -> list[Turn]:
    """Turns at every interior point of a metric polyline; tangents capped to half of each leg."""
    out = []
    n = len(points_m)
    for k in range(1, n - 1):
        leg_in = float(np.hypot(*(points_m[k] - points_m[k - 1])))
        leg_out = float(np.hypot(*(points_m[k + 1] - points_m[k])))
        cap_in = leg_in if k == 1 else leg_in / 2
        cap_out = leg_out if k == n - 2 else leg_out / 2
        turn = turn_at(points_m[k - 1], points_m[k], points_m[k + 1], vessel, k, min(cap_in, cap_out))
        if turn is not None:
            out.append(turn)
    return out
