"""
Vehicle parameter files: Mission Planner / MAVProxy ``.param`` (``NAME,VALUE`` per line, ``#`` comments).

The reader also takes MAVProxy's ``NAME VALUE`` (space or tab) lines, as Mission Planner does.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from usvmission.atomic import write_text
from usvmission.errors import PlanFormatError

_NAME = re.compile(r"^[A-Z][A-Z0-9_]{0,15}$")


def write_params(params: dict[str, float], path: str | Path, note: str = "") -> None:
    """Write ``params`` sorted by name, atomically; ``note`` becomes a comment line."""
    lines = [f"# {note}"] if note else []
    lines += [f"{name},{value:.7g}" for name, value in sorted(params.items())]
    write_text(path, "\n".join(lines) + "\n")


def read_params(path: str | Path) -> dict[str, float]:
    """
    Parameters from a ``.param`` file.

    Raises
    ------
    PlanFormatError
        A line that is not NAME,VALUE (naming the file and line), a bad name or a non-finite value.
    """
    out: dict[str, float] = {}
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PlanFormatError(str(path), "file", type(exc).__name__, "a readable text file") from None
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        fields = [f for f in re.split(r"[,\s]+", line) if f]
        if len(fields) != 2:
            raise PlanFormatError(str(path), f"line {number}", raw.strip(), "NAME,VALUE")
        name, value_text = fields
        if not _NAME.match(name):
            raise PlanFormatError(str(path), f"line {number} name", name, "an ArduPilot parameter name (A-Z, 0-9, _)")
        try:
            value = float(value_text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise PlanFormatError(str(path), f"line {number} value of {name}", value_text, "a finite number")
        out[name] = value
    return out
