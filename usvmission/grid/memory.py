"""
How many cells fit: the grid's size limit comes from the memory this process may use, not a fixed count.

A cell costs at most :data:`BYTES_PER_CELL`: the model's six one-byte layers (labels, eq. 2 neighbour
counts, cost classes, penalty levels, lanes, clear runs), four bytes of labelling scratch while it is
built, the search workspace's 13 (float64 cost, uint8 step, int32 stamp), and the penalty-depth field's 2 a
penalty level (two at most), made when a query's end lies in a penalised area; a grid that gets landmarks
(:mod:`~usvmission.grid.landmarks`) takes 4 bytes a cell more for each. The allowance is the
smallest of: the address-space limit (``ulimit -v``) less what the process has mapped, the cgroup's
``memory.max`` less its ``memory.current``, the machine's available memory, and ``USVMISSION_MEMORY_LIMIT``
(bytes, or with a K/M/G suffix) when set.
"""

from __future__ import annotations

import os
import resource
from pathlib import Path

from usvmission.errors import GridError
from usvmission.grid import landmarks

BYTES_PER_CELL = 28
#: What the interpreter, the libraries and a chart take besides the cells (bytes).
BASE_BYTES = 400 * 2**20
_SUFFIX = {"K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


def _status_kb(field: str) -> float | None:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(field + ":"):
                return float(line.split()[1]) * 1024
    except OSError:
        return None
    return None


def parse_bytes(text: str) -> float | None:
    """Bytes from "3G", "512M", "100" (None if not a size)."""
    text = text.strip().upper().removesuffix("B")
    scale = 1
    if text and text[-1] in _SUFFIX:
        scale, text = _SUFFIX[text[-1]], text[:-1]
    try:
        return float(text) * scale
    except ValueError:
        return None


def memory_allowance() -> tuple[float, str]:
    """``(bytes this process may still take, what limits it)``."""
    found: list[tuple[float, str]] = []
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    if soft != resource.RLIM_INFINITY:
        mapped = _status_kb("VmSize") or 0.0
        found.append((soft - mapped, f"the address-space limit (ulimit -v {soft // 1024})"))
    try:
        limit = Path("/sys/fs/cgroup/memory.max").read_text().strip()
        if limit != "max":
            current = float(Path("/sys/fs/cgroup/memory.current").read_text().strip())
            found.append((float(limit) - current, "the cgroup memory limit"))
    except (OSError, ValueError):
        pass
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                found.append((float(line.split()[1]) * 1024, "the available memory"))
    except OSError:
        pass
    env = os.environ.get("USVMISSION_MEMORY_LIMIT")
    if env:
        value = parse_bytes(env)
        if value is not None:
            found.append((value - (_status_kb("VmRSS") or 0.0), f"USVMISSION_MEMORY_LIMIT={env}"))
    if not found:
        return float("inf"), "no known limit"
    return min(found)


def bytes_per_cell(cells: int) -> int:
    """What a cell of a grid of ``cells`` cells costs at most: :data:`BYTES_PER_CELL`, and its landmark fields."""
    return BYTES_PER_CELL + 4 * landmarks.default_count(cells)


def check_memory(cells: int) -> None:
    """
    Refuse a grid whose cells would not fit, saying how much memory it needs.

    Raises
    ------
    GridError
        ``cells * bytes_per_cell(cells)`` plus the base is more than :func:`memory_allowance`.
    """
    per_cell = bytes_per_cell(cells)
    need = cells * per_cell + BASE_BYTES
    allowance, source = memory_allowance()
    if need > allowance:
        raise GridError(
            f"{cells:.3g} cells need about {need / 2**30:.1f} GiB ({per_cell} bytes a cell plus "
            f"{BASE_BYTES / 2**30:.1f} GiB); {source} leaves {max(allowance, 0) / 2**30:.1f} GiB: use a larger "
            "hex side or a smaller --bbox"
        )
