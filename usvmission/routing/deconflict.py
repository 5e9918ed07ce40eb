"""
Boats in space and time: where each is at every moment (its route at its speed, its holds), the nearest approach of
two, and waits at the start that keep every pair at least a separation apart.

A boat is at its start until it leaves and stays at its last point once done (Rover holds there), so a boat waiting
or finished is still in the water for the others. Between two moments where either boat turns, both move in
straight lines at constant speed, and their nearest approach on that stretch is exact (no sampling).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class TimedTrack:
    """
    A boat's way in a local metric frame: its points and the time it is at each.

    Parameters
    ----------
    name
        The boat.
    xy_m
        (n, 2) points, metres.
    t_s
        (n,) the time at each point, non-decreasing (a hold is the same point twice at two times).
    """

    name: str
    xy_m: FloatArray
    t_s: FloatArray

    def __post_init__(self) -> None:
        if len(self.xy_m) != len(self.t_s) or len(self.t_s) == 0:
            raise ValueError(f"{self.name}: give a time for each of at least one point")
        if np.any(np.diff(self.t_s) < 0):
            raise ValueError(f"{self.name}: the times must not go back")

    @staticmethod
    def sailed(name: str, xy_m: FloatArray, speed_mps: float, holds_s: dict[int, float] | None = None,
               depart_s: float = 0.0) -> TimedTrack:
        """The track of a route sailed at ``speed_mps`` from ``depart_s``, held ``holds_s[k]`` at point k."""
        xy = np.asarray(xy_m, dtype=np.float64)
        holds = holds_s or {}
        pts: list[FloatArray] = []
        times: list[float] = []
        t = depart_s
        for k, p in enumerate(xy):
            if k:
                t += float(np.hypot(*(p - xy[k - 1]))) / speed_mps
            pts.append(p)
            times.append(t)
            if holds.get(k, 0.0) > 0:
                t += holds[k]
                pts.append(p)
                times.append(t)
        return TimedTrack(name, np.array(pts), np.array(times))

    @property
    def end_s(self) -> float:
        """When the boat is done."""
        return float(self.t_s[-1])

    def delayed(self, wait_s: float) -> TimedTrack:
        """The same way, left ``wait_s`` later (the boat waits at its start)."""
        return replace(self, t_s=self.t_s + wait_s)

    def at(self, t_s: FloatArray) -> FloatArray:
        """(m, 2) positions at times ``t_s``: at the start before it, at the end after it."""
        t = np.asarray(t_s, dtype=np.float64)
        if len(self.t_s) == 1:
            return np.repeat(self.xy_m[:1], len(t), axis=0)
        # a hold repeats a time: interpolate on the cumulative index so each moment has one place
        k = np.searchsorted(self.t_s, t, side="right") - 1
        k = np.clip(k, 0, len(self.t_s) - 2)
        t0, t1 = self.t_s[k], self.t_s[k + 1]
        span = t1 - t0
        moving = span > 1e-9
        f = np.where(moving, np.clip((t - t0) / np.where(moving, span, 1.0), 0.0, 1.0), 1.0)
        f = np.where(t < self.t_s[0], 0.0, f)
        return self.xy_m[k] + f[:, None] * (self.xy_m[k + 1] - self.xy_m[k])


@dataclass(frozen=True)
class Approach:
    """The nearest two boats come: how near, when, and where each is then."""

    a: str
    b: str
    distance_m: float
    t_s: float
    a_xy_m: tuple[float, float]
    b_xy_m: tuple[float, float]


def nearest_approach(a: TimedTrack, b: TimedTrack) -> Approach:
    """The exact nearest approach of two boats over all time (both waiting, sailing or done)."""
    times = np.unique(np.concatenate([a.t_s, b.t_s]))
    pa, pb = a.at(times), b.at(times)
    rel = pb - pa
    if len(times) == 1:
        d = float(np.hypot(*rel[0]))
        return Approach(a.name, b.name, d, float(times[0]), (float(pa[0, 0]), float(pa[0, 1])), (float(pb[0, 0]), float(pb[0, 1])))
    p0, p1 = rel[:-1], rel[1:]
    v = p1 - p0
    vv = np.einsum("ij,ij->i", v, v)
    f = np.where(vv > 0, np.clip(-np.einsum("ij,ij->i", p0, v) / np.where(vv > 0, vv, 1.0), 0.0, 1.0), 0.0)
    closest = p0 + f[:, None] * v
    dist = np.hypot(closest[:, 0], closest[:, 1])
    k = int(np.argmin(dist))
    t = float(times[k] + f[k] * (times[k + 1] - times[k]))
    xa, xb = a.at(np.array([t]))[0], b.at(np.array([t]))[0]
    return Approach(a.name, b.name, float(dist[k]), t, (float(xa[0]), float(xa[1])), (float(xb[0]), float(xb[1])))


@dataclass(frozen=True)
class Deconfliction:
    """Waits that keep the boats apart, and every pair's nearest approach with them."""

    waits_s: tuple[float, ...]
    pairs: tuple[Approach, ...]
    separation_m: float

    @property
    def nearest_m(self) -> float:
        """The nearest any two boats come."""
        return min((p.distance_m for p in self.pairs), default=math.inf)

    @property
    def conflicts(self) -> tuple[Approach, ...]:
        """The pairs still nearer than the separation (waits could not part them)."""
        return tuple(p for p in self.pairs if p.distance_m < self.separation_m)


def deconflict(tracks: Sequence[TimedTrack], separation_m: float, step_s: float = 10.0,
               max_wait_s: float = 3600.0) -> Deconfliction:
    """
    Waits at the start, boat by boat, so no two come nearer than ``separation_m``.

    The boat that finishes last never waits (its finish is the makespan); each other, longest first, waits the
    least multiple of ``step_s`` (up to ``max_wait_s``) that keeps it apart from the boats already placed, and no
    more if no wait does (its conflict is then reported in :attr:`Deconfliction.conflicts`).
    """
    if separation_m < 0 or step_s <= 0:
        raise ValueError("separation_m must be >= 0 and step_s > 0")
    order = sorted(range(len(tracks)), key=lambda k: -tracks[k].end_s)
    waits = [0.0] * len(tracks)
    placed: list[TimedTrack] = []
    for k in order:
        track = tracks[k]
        wait = 0.0
        while True:
            moved = track.delayed(wait)
            if all(nearest_approach(moved, other).distance_m >= separation_m for other in placed):
                break
            if wait + step_s > max_wait_s:
                wait, moved = 0.0, track  # no wait parts them: leave it, and say so
                break
            wait += step_s
        waits[k] = wait
        placed.append(moved)
    final = [tracks[k].delayed(waits[k]) for k in range(len(tracks))]
    pairs = tuple(nearest_approach(final[i], final[j]) for i in range(len(final)) for j in range(i + 1, len(final)))
    return Deconfliction(tuple(waits), pairs, separation_m)
