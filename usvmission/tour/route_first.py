"""
Route first, split second: one boat's order of every job (a "giant tour"), cut into one contiguous stretch a boat
with the latest finish as early as possible (Beasley 1983). For survey lines laid side by side this gives each boat a
band of neighbouring lines, which is what a fleet split of a survey should look like; the vehicle-routing solver
(:mod:`usvmission.tour.vrp`) starts from it and improves it.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from usvmission.tour.jobs import Job, Visit, boat_time_s

FloatArray = npt.NDArray[np.float64]

#: Up to this many boats every order of the boats along the giant tour is tried; beyond it, nearest first.
ALL_ORDERS_UP_TO = 4


def directions(d: FloatArray, start: int, jobs: Sequence[Job], order: Sequence[int]) -> list[Visit]:
    """The visits of ``order`` from ``start`` with each line's direction chosen for the least distance (a DP over
    the exit end of each line)."""
    if not order:
        return []
    # cost[e]: least metres to have done the jobs so far, leaving the last one by its end e
    ends0 = jobs[order[0]].ends
    choices = range(len(ends0))
    cost = [float(d[start, ends0[e]]) for e in choices]
    back: list[list[int]] = []
    prev_exits = [ends0[1 - e] if len(ends0) == 2 else ends0[0] for e in choices]
    for j in order[1:]:
        ends = jobs[j].ends
        new_cost, new_back, exits = [], [], []
        for e in range(len(ends)):
            options = [cost[k] + float(d[prev_exits[k], ends[e]]) for k in range(len(cost))]
            k = int(np.argmin(options))
            new_cost.append(options[k])
            new_back.append(k)
            exits.append(ends[1 - e] if len(ends) == 2 else ends[0])
        cost, prev_exits = new_cost, exits
        back.append(new_back)
    e = int(np.argmin(cost))
    entries = [e]
    for b in reversed(back):
        e = b[e]
        entries.append(e)
    entries.reverse()
    return [Visit(j, entry) for j, entry in zip(order, entries)]


def nearest_order(d: FloatArray, start: int, jobs: Sequence[Job]) -> list[int]:
    """Every job, each next the one nearest where the boat is (either end of a line)."""
    left = set(range(len(jobs)))
    here, order = start, []
    while left:
        j, entry = min(((j, e) for j in left for e in range(len(jobs[j].ends))),
                       key=lambda je: float(d[here, jobs[je[0]].ends[je[1]]]))
        order.append(j)
        left.remove(j)
        ends = jobs[j].ends
        here = ends[1 - entry] if len(ends) == 2 else ends[0]
    return order


def _cut(d: FloatArray, starts: Sequence[int], speeds: Sequence[float], jobs: Sequence[Job],
         sequence: Sequence[int], boats: Sequence[int], limit_s: float) -> list[list[Visit]] | None:
    """Boats in the order ``boats`` take the sequence's jobs, each as many as it finishes within ``limit_s``
    (each line turned for the least distance, by the DP of :func:`directions` grown a job at a time); None when
    jobs are left over."""
    shares: list[list[Visit]] = [[] for _ in starts]
    i = 0
    for b in boats:
        take, holds = 0, 0.0
        metres: list[float] = []  # least metres so far, leaving the last job by each of its ends
        exits: list[int] = [starts[b]]
        while i + take < len(sequence):
            job = jobs[sequence[i + take]]
            ends = job.ends
            grown, out = [], []
            for e in range(len(ends)):
                before = min((metres[k] if metres else 0.0) + float(d[exits[k], ends[e]]) for k in range(len(exits)))
                grown.append(before + job.length_m)
                out.append(ends[1 - e] if len(ends) == 2 else ends[0])
            if min(grown) / speeds[b] + holds + job.hold_s > limit_s:
                break
            metres, exits, holds = grown, out, holds + job.hold_s
            take += 1
        shares[b] = directions(d, starts[b], jobs, sequence[i:i + take])
        i += take
    return shares if i == len(sequence) else None


def split_sequence(d: FloatArray, starts: Sequence[int], speeds: Sequence[float], jobs: Sequence[Job],
                   sequence: Sequence[int], tolerance_s: float = 1.0) -> list[list[Visit]]:
    """
    The contiguous cut of ``sequence`` (every job once) among the boats with the least latest finish, to
    ``tolerance_s``: bisection on the finish, each boat order along the sequence tried (nearest first beyond
    :data:`ALL_ORDERS_UP_TO` boats).
    """
    n = len(starts)
    if not sequence:
        return [[] for _ in starts]
    if n <= ALL_ORDERS_UP_TO:
        orders: list[tuple[int, ...]] = list(itertools.permutations(range(n)))
    else:
        first = jobs[sequence[0]].ends[0]
        orders = [tuple(sorted(range(n), key=lambda b: float(d[starts[b], first])))]
    whole = min(boat_time_s(d, starts[b], directions(d, starts[b], jobs, sequence), jobs, speeds[b])[0]
                for b in range(n))
    alone = min(range(n), key=lambda b: boat_time_s(d, starts[b], directions(d, starts[b], jobs, sequence), jobs,
                                                     speeds[b])[0])
    best = [directions(d, starts[b], jobs, sequence) if b == alone else [] for b in range(n)]
    best_s = whole
    for boats in orders:
        lo, hi = 0.0, min(whole, best_s)
        found = _cut(d, starts, speeds, jobs, sequence, boats, hi)
        if found is None:
            continue
        while hi - lo > tolerance_s:
            mid = 0.5 * (lo + hi)
            got = _cut(d, starts, speeds, jobs, sequence, boats, mid)
            if got is None:
                lo = mid
            else:
                hi, found = mid, got
        span = max(boat_time_s(d, starts[b], found[b], jobs, speeds[b])[0] for b in range(n))
        if span < best_s:
            best, best_s = found, span
    return best
