"""
Atomic file writes: a temporary file beside the target, then a rename; and sets of files written as one.

:func:`file_set` stages every file of a set (a plan's ``.json``, ``.geojson``, ``.png``, ``.plan``, ...) in a hidden
folder inside the output folder; only when all are written are they moved into place, with Ctrl-C held off for
those few renames. An interrupted or failed run leaves the previous set whole (and no staging folder).
"""

from __future__ import annotations

import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from usvmission.errors import UsvMissionError


class OutputError(UsvMissionError, OSError):
    """An output file could not be written."""


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """
    Yield a temporary path to write; on success it replaces ``path`` in one rename.

    On any error the temporary file is removed and ``path`` is left as it was.
    """
    target = Path(path)
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=target.parent)
    except OSError as exc:
        raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from None
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the file the usual permissions
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise OutputError(f"cannot write {target}: {exc.strerror or exc}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text(path: str | Path, text: str) -> None:
    """Write a text file atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


@contextmanager
def file_set(out_dir: str | Path) -> Iterator[Path]:
    """
    Yield a staging folder to write a set of files into; on success they replace their namesakes in ``out_dir``
    together. On any error or interrupt nothing in ``out_dir`` changes and the staging folder is removed.
    """
    target = Path(out_dir)
    try:
        target.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=".usvmission-staging-", dir=target))
    except OSError as exc:
        raise OutputError(f"cannot write into {target}: {exc.strerror or exc}") from None
    try:
        yield stage
        names = sorted(p.name for p in stage.iterdir())
        with _no_interrupt():
            for name in names:
                os.replace(stage / name, target / name)
    except OSError as exc:
        raise OutputError(f"cannot write into {target}: {exc.strerror or exc}") from None
    finally:
        shutil.rmtree(stage, ignore_errors=True)


@contextmanager
def _no_interrupt() -> Iterator[None]:
    """Hold SIGINT off for a moment (the renames that commit a set); it is delivered afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pending: list[object] = []
    previous = signal.signal(signal.SIGINT, lambda *a: pending.append(a))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if pending:
            raise KeyboardInterrupt
