"""A flown track as GeoJSON."""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from usvmission.atomic import write_text


def track_geojson(track: list[tuple[float, float, float]]) -> dict[str, Any]:
    """A track as a GeoJSON LineString with times."""
    return {"type": "FeatureCollection", "features": [{
        "type": "Feature", "properties": {"kind": "track", "time_s": [t for t, _, _ in track]},
        "geometry": {"type": "LineString", "coordinates": [[lon, lat] for _, lat, lon in track]},
    }]}


class TrackWriter:
    """
    A track written as it grows: the whole GeoJSON rewritten atomically (so a reader never sees half a file, and
    a killed monitor leaves a readable track to its last write), at most every ``interval_s`` wall seconds, and
    never more often than 20 times as long as the last write took (an hours-long track costs no more than 5 %
    of the time in rewriting).
    """

    def __init__(self, path: str | Path, interval_s: float = 1.0, clock: Callable[[], float] = time.monotonic) -> None:
        self.path = Path(path)
        self.interval_s = interval_s
        self.clock = clock
        self._next = -math.inf
        self._written = -1
        self._track: list[tuple[float, float, float]] | None = None

    def update(self, track: list[tuple[float, float, float]]) -> None:
        """Write the track if it grew and the last write was long enough ago."""
        self._track = track
        now = self.clock()
        if now >= self._next and len(track) != self._written:
            self._write(track)
            took = self.clock() - now
            self._next = now + max(self.interval_s, 20.0 * took)

    def flush(self) -> None:
        """Write the last track given, whatever the interval (at the end of the watch)."""
        if self._track is not None and len(self._track) != self._written:
            self._write(self._track)

    def _write(self, track: list[tuple[float, float, float]]) -> None:
        write_text(self.path, json.dumps(track_geojson(track)))
        self._written = len(track)
