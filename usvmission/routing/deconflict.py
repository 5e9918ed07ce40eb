"""
Boats in space and time: where each is at every moment (its route at its speed, its holds), the nearest approach of
two, and waits at the start that keep every pair at least a separation apart.

A boat is at its start until it leaves and stays at its last point once done (Rover holds there), so a boat waiting
or finished is still in the water for the others. Between two moments where either boat turns, both move in
straight lines at constant speed, and their nearest approach on that stretch is exact (no sampling).

No boat keeps to a timetable: starts an operator gives by hand lie seconds apart, turns and wind slow one and not
another. With a schedule slack of ``slack_s`` two boats count as near where either could be at any moment within
``slack_s`` of the other's: the nearest approach is then taken over every pairing of their positions at most
``slack_s`` apart in time, sampled every :data:`SLACK_STEP_S` (two boats can come nearer between two samples by at
most half a step at both their speeds: under 3 m at 3 m/s each).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: Seconds between the moments compared when the nearest approach allows a schedule slack.
SLACK_STEP_S = 1.0
#: Waits judged at once with a slack (the first block's least parting wait ends the search).
WAIT_BLOCK = 32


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
    def top_speed_mps(self) -> float:
        """The fastest it sails on any stretch (0 for a boat that never moves)."""
        dt = np.diff(self.t_s)
        d = np.hypot(*np.diff(self.xy_m, axis=0).T)
        moving = dt > 1e-9
        return float(np.max(d[moving] / dt[moving])) if moving.any() else 0.0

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


def shared_launch(a: TimedTrack, b: TimedTrack, launch_m: float) -> bool:
    """Whether two boats start within ``launch_m`` of each other (one slipway, one pontoon)."""
    return launch_m > 0 and float(np.hypot(*(a.xy_m[0] - b.xy_m[0]))) < launch_m


def leaving(positions: FloatArray, starts: tuple[FloatArray, FloatArray], launch_m: float) -> npt.NDArray[np.bool_]:
    """For a boat's positions in time order: whether it has not yet been ``launch_m`` from both boats' starts."""
    off = np.minimum(np.hypot(*(positions - starts[0]).T), np.hypot(*(positions - starts[1]).T))
    return np.cumprod(off < launch_m).astype(bool)


def nearest_approach(a: TimedTrack, b: TimedTrack, slack_s: float = 0.0, launch_m: float = 0.0) -> Approach:
    """
    The nearest approach of two boats over all time (both waiting, sailing or done): exact without a slack; with
    ``slack_s``, the nearest of every two positions at most ``slack_s`` apart in time, both sampled every
    :data:`SLACK_STEP_S`. Boats that start within ``launch_m`` of each other (:func:`shared_launch`) are not judged
    while both are still leaving it (not yet ``launch_m`` from their starts): boats launched from one place lie
    side by side there and go one after the other (sampled, as with a slack). A boat is leaving until it is
    ``launch_m`` from both starts.
    """
    if slack_s < 0:
        raise ValueError(f"slack_s must be >= 0, got {slack_s:g}")
    if slack_s > 0 or shared_launch(a, b, launch_m):
        return _slack_approach(a, b, slack_s, launch_m if shared_launch(a, b, launch_m) else 0.0)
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


def _slack_approach(a: TimedTrack, b: TimedTrack, slack_s: float, launch_m: float = 0.0) -> Approach:
    """The nearest approach of two boats allowing each ``slack_s`` off the other's time, not judged while both are
    leaving a shared launch of ``launch_m`` (see :func:`nearest_approach`)."""
    lo = math.floor((min(a.t_s[0], b.t_s[0]) - slack_s) / SLACK_STEP_S) * SLACK_STEP_S  # on the grid the waits use
    hi = max(a.end_s, b.end_s) + slack_s
    times = np.arange(lo, hi + SLACK_STEP_S, SLACK_STEP_S)
    pa, pb = a.at(times), b.at(times)
    ends = (a.xy_m[0], b.xy_m[0])
    za, zb = (leaving(pa, ends, launch_m), leaving(pb, ends, launch_m)) if launch_m > 0 else (None, None)
    reach = int(math.ceil(slack_s / SLACK_STEP_S))
    best, at, shift = math.inf, 0, 0
    for k in range(-reach, reach + 1):  # b k steps later than a
        ia, ib = (slice(0, len(pa) - k), slice(k, None)) if k >= 0 else (slice(-k, None), slice(0, len(pb) + k))
        d = np.hypot(*(pb[ib] - pa[ia]).T)
        if za is not None and zb is not None:
            d = np.where(za[ia] & zb[ib], math.inf, d)
        j = int(np.argmin(d))
        if d[j] < best:
            best, at, shift = float(d[j]), j + max(0, -k), k
    xa, xb = pa[at], pb[at + shift]
    return Approach(a.name, b.name, best, float(times[at]), (float(xa[0]), float(xa[1])),
                    (float(xb[0]), float(xb[1])))


def wait_distances(moving: TimedTrack, other: TimedTrack, waits: int, slack_s: float, first: int = 0,
                   launch_m: float = 0.0) -> FloatArray:
    """
    The nearest approach (as :func:`nearest_approach` with ``slack_s`` and ``launch_m``) of ``moving`` left ``w``
    steps of :data:`SLACK_STEP_S` later to ``other``, for every ``w`` from ``first`` to ``waits``: each time shift
    between the two sampled once, not once a wait.
    """
    launch_m = launch_m if shared_launch(moving, other, launch_m) else 0.0
    dt = SLACK_STEP_S
    reach = int(math.ceil(slack_s / dt))
    lo = math.floor((min(moving.t_s[0], other.t_s[0]) - slack_s) / dt) * dt
    hi = max(moving.end_s + waits * dt, other.end_s) + slack_s
    times = np.arange(lo, hi + dt, dt)
    po = other.at(times)
    n = len(times)
    # moving's positions on the grid's steps from (waits + reach) before it: moving o steps late is the slice from
    # waits + reach - o
    pm = moving.at(lo + dt * np.arange(-(waits + reach), n + reach - first + 1))
    shifts = np.arange(first - reach, waits + reach + 1)
    windows = np.lib.stride_tricks.sliding_window_view(pm, (n, 2))[:, 0]
    if launch_m > 0:  # moving's start is where it is until it leaves: its leaving flags slide with it
        ends = (moving.xy_m[0], other.xy_m[0])
        zm = np.lib.stride_tricks.sliding_window_view(leaving(pm, ends, launch_m), n)
        zo = leaving(po, ends, launch_m)
    near = np.empty(len(shifts))
    chunk = max(1, 4_000_000 // max(n, 1))
    for c in range(0, len(shifts), chunk):
        rows = waits + reach - shifts[c:c + chunk]
        part = windows[rows]
        d = np.hypot(part[..., 0] - po[:, 0], part[..., 1] - po[:, 1])
        if launch_m > 0:
            d = np.where(zm[rows] & zo, math.inf, d)
        near[c:c + chunk] = d.min(axis=1)
    # a wait w sees every shift within its reach: a sliding minimum
    return np.asarray(np.lib.stride_tricks.sliding_window_view(near, 2 * reach + 1).min(axis=1), dtype=np.float64)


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
               max_wait_s: float = 3600.0, slack_s: float = 0.0) -> Deconfliction:
    """
    Waits at the start, boat by boat, so no two come nearer than ``separation_m``.

    The boat that finishes last never waits (its finish is the makespan); each other, longest first, waits the
    least multiple of ``step_s`` (up to ``max_wait_s``) that keeps it apart from the boats already placed; where no
    wait does, the one that keeps it farthest from them (its conflict is then reported in
    :attr:`Deconfliction.conflicts`). Boats that start within ``separation_m`` of each other are not judged while
    both are still leaving there (:func:`nearest_approach`): one waits until the other is away. With ``slack_s`` two
    boats are kept apart though one runs up to ``slack_s`` ahead of or behind the other (:func:`nearest_approach`).
    """
    if separation_m < 0 or step_s <= 0:
        raise ValueError("separation_m must be >= 0 and step_s > 0")
    if slack_s > 0 and abs(step_s / SLACK_STEP_S - round(step_s / SLACK_STEP_S)) > 1e-9:
        raise ValueError(f"with a slack, step_s must be a whole number of {SLACK_STEP_S:g} s steps, got {step_s:g}")
    order = sorted(range(len(tracks)), key=lambda k: -tracks[k].end_s)
    waits = [0.0] * len(tracks)
    placed: list[TimedTrack] = []
    steps = int(max_wait_s // step_s)
    for k in order:
        track = tracks[k]
        if slack_s > 0 and placed:  # the waits' approaches a block of waits at a time, up to one that parts them
            per = round(step_s / SLACK_STEP_S)
            blocks: list[FloatArray] = []
            for w0 in range(0, steps + 1, WAIT_BLOCK):
                w1 = min(steps, w0 + WAIT_BLOCK - 1)
                blocks.append(np.min([wait_distances(track, other, w1 * per, slack_s, w0 * per, separation_m)[::per]
                                      for other in placed], axis=0))
                if blocks[-1].max() >= separation_m:
                    break
            near = np.concatenate(blocks)
        else:  # exact: wait by wait, up to the first that parts them
            found: list[float] = []
            for w in range(steps + 1):
                found.append(min((nearest_approach(track.delayed(w * step_s), other, 0.0, separation_m).distance_m
                                  for other in placed), default=math.inf))
                if found[-1] >= separation_m:
                    break
            near = np.array(found)
        apart = np.flatnonzero(near >= separation_m)
        # the least wait that parts it from the boats placed; if none does, the one that keeps it farthest
        wait = float((apart[0] if len(apart) else int(np.argmax(near))) * step_s)
        waits[k] = wait
        placed.append(track.delayed(wait))
    final = [tracks[k].delayed(waits[k]) for k in range(len(tracks))]
    pairs = tuple(nearest_approach(final[i], final[j], slack_s, separation_m) for i in range(len(final))
                  for j in range(i + 1, len(final)))
    return Deconfliction(tuple(waits), pairs, separation_m)
