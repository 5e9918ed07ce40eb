"""
What a fleet shares: jobs (task points and survey lines), a boat's visits of them, and the time a boat takes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Job:
    """
    One thing a boat does: a task point or a survey line.

    Parameters
    ----------
    name
        What it is called in reports.
    ends
        Places in the distance matrix: one for a point, two for a line (sailed from either to the other).
    length_m
        The line's own length (0 for a point): sailed at the boat's speed, from one end to the other.
    hold_s
        Time held there (a task point's dwell).
    """

    name: str
    ends: tuple[int, ...]
    length_m: float = 0.0
    hold_s: float = 0.0

    def __post_init__(self) -> None:
        if len(self.ends) not in (1, 2):
            raise ValueError(f"job {self.name!r}: a point has one end and a line two, got {len(self.ends)}")
        if self.length_m < 0 or self.hold_s < 0:
            raise ValueError(f"job {self.name!r}: length_m and hold_s must be >= 0")

    @property
    def is_line(self) -> bool:
        """Whether the job is a line (two ends)."""
        return len(self.ends) == 2


@dataclass(frozen=True)
class Visit:
    """One job in a boat's order: its index in the jobs, and the end it is entered from (0 or 1)."""

    job: int
    entry: int

    def places(self, jobs: Sequence[Job]) -> tuple[int, int]:
        """Matrix places where the boat enters and leaves the job."""
        ends = jobs[self.job].ends
        return (ends[0], ends[0]) if len(ends) == 1 else (ends[self.entry], ends[1 - self.entry])


@dataclass(frozen=True)
class Split:
    """The jobs shared among the boats: each boat's visits in order and its finish."""

    visits: tuple[tuple[Visit, ...], ...]
    #: Each boat's time from its start to the end of its last job (s).
    duration_s: tuple[float, ...]
    #: Each boat's metres sailed (transits and lines).
    distance_m: tuple[float, ...]
    time_s: float

    @property
    def makespan_s(self) -> float:
        """When the last boat finishes (s)."""
        return max(self.duration_s, default=0.0)


def boat_time_s(distance_m: FloatArray, start: int, visits: Sequence[Visit], jobs: Sequence[Job],
                speed_mps: float) -> tuple[float, float]:
    """A boat's (time, metres) for its visits in order from ``start``: transits and lines at ``speed_mps``, holds."""
    here, metres, holds = start, 0.0, 0.0
    for v in visits:
        entry, exit_ = v.places(jobs)
        metres += float(distance_m[here, entry]) + float(jobs[v.job].length_m)
        holds += float(jobs[v.job].hold_s)
        here = exit_
    return metres / speed_mps + holds, metres
