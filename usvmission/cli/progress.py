"""Progress bars on a terminal, silence when piped."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any


def bar_callback(enabled: bool | None = None) -> tuple[Callable[[str, int, int], None], Callable[[], None]]:
    """A ``(stage, done, total)`` callback drawing tqdm bars on stderr, and a closer."""
    show = sys.stderr.isatty() if enabled is None else enabled
    bars: dict[str, Any] = {}

    def update(stage: str, done: int, total: int) -> None:
        if not show:
            return
        from tqdm import tqdm

        bar = bars.get(stage)
        if bar is None:
            bar = bars[stage] = tqdm(total=total, desc=stage, unit="step", leave=False, file=sys.stderr)
        bar.n = done
        bar.refresh()

    def close() -> None:
        for bar in bars.values():
            bar.close()
        bars.clear()

    return update, close
