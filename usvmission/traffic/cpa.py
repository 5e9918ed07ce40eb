"""
Closest point of approach between two vessels moving at constant velocity, and between a vessel on a
timed route (straight legs, each at its own velocity) and one moving at constant velocity.

Everything is in a local plane in metres and seconds; velocities are (east, north) in m/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


def cpa_tcpa(dx_m: npt.ArrayLike, dy_m: npt.ArrayLike, dvx_mps: npt.ArrayLike,
             dvy_mps: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """
    CPA and TCPA of a target relative to our boat, both at constant velocity.

    Parameters
    ----------
    dx_m, dy_m
        The target's position less ours, now.
    dvx_mps, dvy_mps
        The target's velocity less ours.

    Returns
    -------
    cpa_m, tcpa_s
        The least distance between the two if both hold their course and speed, and when (seconds from now;
        negative when the two are already drawing apart, then the CPA is the distance now). Where the
        relative velocity is zero the distance never changes: the CPA is the distance now, its time 0.
    """
    dx, dy = np.asarray(dx_m, dtype=np.float64), np.asarray(dy_m, dtype=np.float64)
    vx, vy = np.asarray(dvx_mps, dtype=np.float64), np.asarray(dvy_mps, dtype=np.float64)
    vv = vx * vx + vy * vy
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(vv > 0, -(dx * vx + dy * vy) / np.where(vv > 0, vv, 1.0), 0.0)
    ahead = np.maximum(t, 0.0)
    cpa = np.hypot(dx + vx * ahead, dy + vy * ahead)
    return np.asarray(cpa, dtype=np.float64), np.asarray(t, dtype=np.float64)


@dataclass(frozen=True)
class Approach:
    """The closest approach of two timed tracks: how close, when, and where each was."""

    distance_m: float
    time_s: float
    own_xy_m: tuple[float, float]
    other_xy_m: tuple[float, float]


def _at(t: FloatArray, x: FloatArray, y: FloatArray, when: FloatArray) -> tuple[FloatArray, FloatArray]:
    return np.interp(when, t, x), np.interp(when, t, y)


def timeline_cpa(own: tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike],
                 other: tuple[npt.ArrayLike, npt.ArrayLike, npt.ArrayLike]) -> Approach | None:
    """
    The least distance between two vessels, each on a timed track, while both tracks last.

    Parameters
    ----------
    own, other
        ``(times_s, xs_m, ys_m)``: the vertices of a track and the time it is at each (non-decreasing; a
        repeated vertex is a hold). Between vertices each moves straight at constant speed.

    Returns
    -------
    Approach or None
        None when the two tracks' times do not overlap.

    Notes
    -----
    Both tracks are cut at every vertex time of either; on each piece the relative position moves in a
    straight line, so its least distance is the closed form of :func:`cpa_tcpa`, clipped to the piece.
    """
    t1, x1, y1 = (np.asarray(v, dtype=np.float64) for v in own)
    t2, x2, y2 = (np.asarray(v, dtype=np.float64) for v in other)
    if t1.size == 0 or t2.size == 0:
        return None
    lo, hi = max(t1[0], t2[0]), min(t1[-1], t2[-1])
    if hi < lo:
        return None
    cuts = np.unique(np.concatenate([[lo, hi], t1[(t1 > lo) & (t1 < hi)], t2[(t2 > lo) & (t2 < hi)]]))
    ax, ay = _at(t1, x1, y1, cuts)
    bx, by = _at(t2, x2, y2, cuts)
    rx, ry = bx - ax, by - ay
    if cuts.size == 1:
        return Approach(float(np.hypot(rx[0], ry[0])), float(cuts[0]), (float(ax[0]), float(ay[0])),
                        (float(bx[0]), float(by[0])))
    dt = np.diff(cuts)
    wx, wy = np.diff(rx), np.diff(ry)  # relative displacement over each piece
    ww = wx * wx + wy * wy
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(ww > 0, -(rx[:-1] * wx + ry[:-1] * wy) / np.where(ww > 0, ww, 1.0), 0.0)
    f = np.clip(f, 0.0, 1.0)
    d = np.hypot(rx[:-1] + wx * f, ry[:-1] + wy * f)
    k = int(np.argmin(d))
    when = float(cuts[k] + f[k] * dt[k])
    own_x, own_y = _at(t1, x1, y1, np.array([when]))
    oth_x, oth_y = _at(t2, x2, y2, np.array([when]))
    return Approach(float(d[k]), when, (float(own_x[0]), float(own_y[0])), (float(oth_x[0]), float(oth_y[0])))


def straight_track(t_s: float, xy_m: tuple[float, float], v_mps: tuple[float, float],
                   until_s: float) -> tuple[list[float], list[float], list[float]]:
    """A constant-velocity track from ``t_s`` (at ``xy_m``) to ``until_s``, as :func:`timeline_cpa` takes it."""
    end = max(until_s, t_s)
    return ([t_s, end], [xy_m[0], xy_m[0] + v_mps[0] * (end - t_s)], [xy_m[1], xy_m[1] + v_mps[1] * (end - t_s)])
