"""
Dubins paths: the shortest way between two poses for a boat that only goes forward and turns no tighter than a
radius (Dubins 1957; the six words of Shkel and Lumelsky 2001).

A survey's turn from one line into the next is planned as one (issue 32): a U-turn between lines two turn radii
apart is a half circle, a closer pair a pear-shaped three-arc turn, a farther one arc, straight, arc. The path is
laid as waypoints along its arcs (:meth:`DubinsPath.points`), so the autopilot sails the turn that was judged.

Poses are (x, y, heading) in a local metric frame, the heading in radians anticlockwise from +x (east).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

TWO_PI = 2.0 * math.pi

#: The six words: L a left (anticlockwise) arc, R a right one, S straight.
WORDS = ("LSL", "RSR", "LSR", "RSL", "RLR", "LRL")


@dataclass(frozen=True)
class DubinsPath:
    """
    One Dubins path.

    Attributes
    ----------
    start
        The start pose (x, y, heading_rad).
    word
        Its three segments' kinds, e.g. ``"LSL"``.
    lengths_m
        The three segments' lengths, metres.
    radius_m
        The turn radius.
    """

    start: tuple[float, float, float]
    word: str
    lengths_m: tuple[float, float, float]
    radius_m: float

    @property
    def length_m(self) -> float:
        """The whole path's length."""
        return float(sum(self.lengths_m))

    def points(self, arc_step_rad: float = math.pi / 6) -> FloatArray:
        """
        ``(n, 2)`` points along the path: its start, each arc cut into equal steps of at most ``arc_step_rad``,
        and every segment's end (a straight segment adds only its end).
        """
        x, y, th = self.start
        out = [(x, y)]
        r = self.radius_m
        for kind, seg in zip(self.word, self.lengths_m):
            if seg <= 1e-6 * max(1.0, r):  # a segment of no length (rounding of the formulas) adds no point
                continue
            if kind == "S":
                x, y = x + seg * math.cos(th), y + seg * math.sin(th)
                out.append((x, y))
                continue
            turn = seg / r
            n = max(1, math.ceil(turn / arc_step_rad - 1e-9))
            sign = 1.0 if kind == "L" else -1.0
            cx, cy = x - sign * r * math.sin(th), y + sign * r * math.cos(th)  # the circle's centre
            for k in range(1, n + 1):
                a = th + sign * turn * k / n
                out.append((cx + sign * r * math.sin(a), cy - sign * r * math.cos(a)))
            th += sign * turn
            x, y = out[-1]
        return np.array(out, dtype=np.float64)

    def end(self) -> tuple[float, float, float]:
        """The pose at the path's end."""
        x, y, th = self.start
        r = self.radius_m
        for kind, seg in zip(self.word, self.lengths_m):
            if kind == "S":
                x, y = x + seg * math.cos(th), y + seg * math.sin(th)
            else:
                sign = 1.0 if kind == "L" else -1.0
                cx, cy = x - sign * r * math.sin(th), y + sign * r * math.cos(th)
                th += sign * seg / r
                x, y = cx + sign * r * math.sin(th), cy - sign * r * math.cos(th)
        return x, y, th % TWO_PI


def _mod(a: float) -> float:
    m = a % TWO_PI
    return 0.0 if m > TWO_PI - 1e-9 else m  # a turn a rounding short of a whole circle is none


def word_lengths(word: str, a: float, b: float, d: float) -> tuple[float, float, float] | None:
    """(t, p, q) of ``word`` in units of the radius, for the normalised problem; None where it does not exist."""
    sa, sb, ca, cb = math.sin(a), math.sin(b), math.cos(a), math.cos(b)
    cab = math.cos(a - b)
    if word == "LSL":
        p2 = 2 + d * d - 2 * cab + 2 * d * (sa - sb)
        if p2 < 0:
            return None
        tmp = math.atan2(cb - ca, d + sa - sb)
        return _mod(-a + tmp), math.sqrt(p2), _mod(b - tmp)
    if word == "RSR":
        p2 = 2 + d * d - 2 * cab + 2 * d * (sb - sa)
        if p2 < 0:
            return None
        tmp = math.atan2(ca - cb, d - sa + sb)
        return _mod(a - tmp), math.sqrt(p2), _mod(-b + tmp)
    if word == "LSR":
        p2 = -2 + d * d + 2 * cab + 2 * d * (sa + sb)
        if p2 < 0:
            return None
        p = math.sqrt(p2)
        tmp = math.atan2(-ca - cb, d + sa + sb) - math.atan2(-2.0, p)
        return _mod(-a + tmp), p, _mod(-b + tmp)
    if word == "RSL":
        p2 = -2 + d * d + 2 * cab - 2 * d * (sa + sb)
        if p2 < 0:
            return None
        p = math.sqrt(p2)
        tmp = math.atan2(ca + cb, d - sa - sb) - math.atan2(2.0, p)
        return _mod(a - tmp), p, _mod(b - tmp)
    if word == "RLR":
        c = (6 - d * d + 2 * cab + 2 * d * (sa - sb)) / 8
        if abs(c) > 1:
            return None
        p = _mod(TWO_PI - math.acos(c))
        t = _mod(a - math.atan2(ca - cb, d - sa + sb) + p / 2)
        return t, p, _mod(a - b - t + p)
    c = (6 - d * d + 2 * cab + 2 * d * (sb - sa)) / 8  # LRL
    if abs(c) > 1:
        return None
    p = _mod(TWO_PI - math.acos(c))
    t = _mod(-a - math.atan2(ca - cb, d + sa - sb) + p / 2)
    return t, p, _mod(b - a - t + p)


def dubins_paths(start: tuple[float, float, float], goal: tuple[float, float, float],
                 radius_m: float) -> list[DubinsPath]:
    """
    Every Dubins word's path from ``start`` to ``goal`` at ``radius_m`` that exists and ends at ``goal``, the
    shortest first.

    Raises
    ------
    ValueError
        ``radius_m`` is not a finite number > 0.
    """
    if not (math.isfinite(radius_m) and radius_m > 0):
        raise ValueError(f"radius_m must be a finite number > 0, got {radius_m!r}")
    dx, dy = goal[0] - start[0], goal[1] - start[1]
    d = math.hypot(dx, dy) / radius_m
    if d < 1e-12:  # the same place: the direction between them means nothing
        d, dx, dy = 0.0, 0.0, 0.0
    phi = math.atan2(dy, dx) if d > 0 else 0.0
    a, b = _mod(start[2] - phi), _mod(goal[2] - phi)
    scale = max(1.0, math.hypot(dx, dy))
    found = []
    for word in WORDS:
        tpq = word_lengths(word, a, b, d)
        if tpq is None:
            continue
        path = DubinsPath((float(start[0]), float(start[1]), float(start[2])), word,
                          (tpq[0] * radius_m, tpq[1] * radius_m, tpq[2] * radius_m), radius_m)
        ex, ey, eth = path.end()
        off = abs(math.remainder(eth - goal[2], TWO_PI))
        if math.hypot(ex - goal[0], ey - goal[1]) <= 1e-6 * scale + 1e-9 and off <= 1e-6:
            found.append(path)
    found.sort(key=lambda p: p.length_m)
    return found


def dubins_path(start: tuple[float, float, float], goal: tuple[float, float, float], radius_m: float) -> DubinsPath:
    """The shortest Dubins path from ``start`` to ``goal`` turning at ``radius_m`` (:func:`dubins_paths`)."""
    paths = dubins_paths(start, goal, radius_m)
    if not paths:  # not met: one of LSL, RSR always exists; kept as a guard on rounding
        raise ValueError(f"no Dubins path from {start} to {goal} at radius {radius_m:g} m")
    return paths[0]


def pose_at_end(line: FloatArray) -> tuple[float, float, float]:
    """The pose at a polyline's last point, heading along its last segment."""
    (x0, y0), (x1, y1) = line[-2], line[-1]
    return float(x1), float(y1), math.atan2(y1 - y0, x1 - x0) % TWO_PI


def pose_at_start(line: FloatArray) -> tuple[float, float, float]:
    """The pose at a polyline's first point, heading along its first segment."""
    (x0, y0), (x1, y1) = line[0], line[1]
    return float(x0), float(y0), math.atan2(y1 - y0, x1 - x0) % TWO_PI
