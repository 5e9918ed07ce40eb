"""Progress bars on a terminal, silence when piped."""

from __future__ import annotations

import sys
from collections.abc import Callable
from typing import Any


def peak_memory() -> str:
    """The process's peak resident memory so far, e.g. ``"peak 412 MB"`` (empty where the platform does not say)."""
    try:
        import resource
    except ImportError:  # not on Windows
        return ""
    kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # kilobytes on Linux
    return f"peak {kib / 1024:.0f} MB"


def bar_callback(enabled: bool | None = None) -> tuple[Callable[..., None], Callable[[], None]]:
    """A ``(stage, done, total[, note])`` callback drawing tqdm bars on stderr (``note`` after the bar), and a
    closer."""
    show = sys.stderr.isatty() if enabled is None else enabled
    bars: dict[str, Any] = {}

    def update(stage: str, done: int, total: int, note: str = "") -> None:
        if not show:
            return
        from tqdm import tqdm

        bar = bars.get(stage)
        if bar is None:
            bar = bars[stage] = tqdm(total=total, desc=stage, unit="step", leave=False, file=sys.stderr)
        bar.n = done
        bar.set_postfix_str(note or peak_memory(), refresh=False)  # long work: what it has taken so far
        bar.refresh()

    def close() -> None:
        for bar in bars.values():
            bar.close()
        bars.clear()

    return update, close


def warn(text: str) -> None:
    """One ``warning: ...`` line on stderr (above any progress bar)."""
    line = f"warning: {text}"
    if sys.stderr.isatty():
        from tqdm import tqdm

        tqdm.write(line, file=sys.stderr)
    else:
        print(line, file=sys.stderr, flush=True)


def compile_notice() -> None:
    """
    On a terminal, say once that the first run compiles the numba kernels (about 20 s).

    numba caches compiled kernels beside the modules (``__pycache__/*.nbi``); none there means this is the
    first run. ``make`` warms the cache at install, so a user of the README's commands never waits silently.
    """
    if not sys.stderr.isatty():
        return
    from pathlib import Path

    import usvmission

    root = Path(usvmission.__file__).parent
    if not any(root.glob("*/__pycache__/*.nbi")):
        print("compiling the planning kernels on first use (about 20 s; later runs start at once)...",
              file=sys.stderr, flush=True)


#: Outputs bigger than this are announced before they are written.
BIG_OUTPUT_BYTES = 50 * 1024 * 1024


def big_output_warning(path: str, estimated_bytes: float, alternative: str) -> None:
    """Warn (always, on stderr) before writing an output of more than 50 MB, with what to do instead."""
    if estimated_bytes > BIG_OUTPUT_BYTES:
        warn(f"{path} will be about {estimated_bytes / 1e6:.0f} MB; {alternative}")
