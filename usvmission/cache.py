"""
A disk cache of read charts and built environment models, the way OpenCPN keeps SENC files.

An entry is keyed by what it was made from: the bytes of every chart file read (cells, their updates,
catalogues), the reader's options, the date (charted periods and chart-age notes depend on it), the
vessel, the hex side, the box, the grid kind and the area policy, and the code that made it (the package's
source files' sizes and times). Any change makes a new key, so a stale entry is never found; entries are
written atomically (a temporary file renamed into place), so two processes sharing the folder each see a
whole entry or none. Each file holds a magic line, the key and a SHA-256 of its payload: a corrupt,
truncated or foreign entry is deleted and rebuilt with a notice, never trusted. The folder is kept under
``max_bytes`` by removing the entries least recently used. An unwritable folder is a warning and the job
goes on without the cache.

The entries are pickles: the folder must be the user's own (the default is ``$XDG_CACHE_HOME/usvmission``).
"""

from __future__ import annotations

import datetime as dt
import functools
import hashlib
import os
import pickle
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from usvmission.atomic import atomic_path

MAGIC = b"usvmission-cache 1\n"
#: Default bound of the cache folder.
DEFAULT_MAX_BYTES = 2 * 1024**3
T = TypeVar("T")


def default_folder() -> Path:
    """``$USVMISSION_CACHE_DIR``, else ``$XDG_CACHE_HOME/usvmission``, else ``~/.cache/usvmission``."""
    if os.environ.get("USVMISSION_CACHE_DIR"):
        return Path(os.environ["USVMISSION_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "usvmission"


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """A digest of the package's source files (size and modification time of each), once a process: new code,
    new keys."""
    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        st = path.stat()
        h.update(f"{path.relative_to(root)}:{st.st_size}:{st.st_mtime_ns};".encode())
    return h.hexdigest()[:16]


def chart_files(paths: Iterable[str | Path]) -> list[Path]:
    """Every file a chart read may use: the files given, their update files, and everything under folders given."""
    out: set[Path] = set()
    for item in paths:
        p = Path(item)
        if p.is_dir():
            out.update(f for f in p.rglob("*") if f.is_file())
        elif p.is_file():
            out.add(p)
            if p.suffix == ".000":
                out.update(f for f in p.parent.glob(p.stem + ".[0-9][0-9][0-9]") if f.is_file())
            if p.name.upper() == "CATALOG.031":
                out.update(f for f in p.parent.rglob("*") if f.is_file())
    return sorted(out)


def contents_key(paths: Iterable[str | Path]) -> str:
    """SHA-256 over the names and bytes of every chart file (editions and updates included)."""
    h = hashlib.sha256()
    for f in chart_files(paths):
        h.update(f.name.encode() + b"\0")
        with open(f, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    return h.hexdigest()


@dataclass
class DiskCache:
    """
    A folder of cache entries.

    Parameters
    ----------
    folder
        Where the entries live (made when first written).
    max_bytes
        Bound on the folder's entries; the least recently used are removed beyond it.
    notice
        Called with one line for each notice (a corrupt entry rebuilt, an unwritable folder).
    """

    folder: Path
    max_bytes: int = DEFAULT_MAX_BYTES
    notice: Callable[[str], None] = lambda text: None
    hits: list[str] = field(default_factory=list)
    misses: list[str] = field(default_factory=list)
    _disabled: bool = False

    def key(self, kind: str, parts: Sequence[object]) -> str:
        """The entry name for ``kind`` made from ``parts`` (their reprs, the code version and the date)."""
        text = repr((kind, code_version(), dt.date.today().isoformat(), *parts))
        return f"{kind}-{hashlib.sha256(text.encode()).hexdigest()[:32]}"

    def get_or_make(self, kind: str, parts: Sequence[object], make: Callable[[], T]) -> T:
        """The entry for ``(kind, parts)``, made by ``make`` and stored when missing or unusable."""
        name = self.key(kind, parts)
        found = self._load(name)
        if found is not None:
            self.hits.append(kind)
            return found  # type: ignore[no-any-return]
        self.misses.append(kind)
        value = make()
        self._store(name, value)
        return value

    def get(self, kind: str, parts: Sequence[object]) -> Any:
        """The entry for ``(kind, parts)``, or None when there is none usable (counted as a hit or a miss)."""
        found = self._load(self.key(kind, parts))
        (self.hits if found is not None else self.misses).append(kind)
        return found

    def put(self, kind: str, parts: Sequence[object], value: object) -> None:
        """Store ``value`` as the entry for ``(kind, parts)``."""
        self._store(self.key(kind, parts), value)

    def _path(self, name: str) -> Path:
        return self.folder / f"{name}.pkl"

    def _load(self, name: str) -> Any:
        path = self._path(name)
        try:
            with open(path, "rb") as fh:
                data = fh.read()
        except FileNotFoundError:
            return None
        except OSError as exc:
            self.notice(f"cache entry {path} cannot be read ({exc.strerror or exc}): rebuilt")
            return None
        why = ""
        value = None
        head = len(MAGIC)
        if not data.startswith(MAGIC) or len(data) < head + 64 + 32:
            why = "not a usvmission cache entry, or truncated"
        else:
            digest, stored_name, payload = data[head:head + 64], data[head + 64:head + 96], data[head + 96:]
            if hashlib.sha256(payload).hexdigest().encode() != digest:
                why = "its checksum does not match"
            elif stored_name.decode(errors="replace") != name.split("-", 1)[1][:32]:
                why = "it belongs to another key"
            else:
                try:
                    value = pickle.loads(payload)
                except Exception as exc:  # noqa: BLE001 - any failure to unpickle means rebuild
                    why = f"it does not load ({type(exc).__name__})"
        if why:
            self.notice(f"cache entry {path.name} is corrupt ({why}): rebuilt")
            path.unlink(missing_ok=True)
            return None
        try:
            os.utime(path)  # recently used
        except OSError:
            pass
        return value

    def _store(self, name: str, value: object) -> None:
        if self._disabled:
            return
        payload = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        digest = hashlib.sha256(payload).hexdigest().encode()
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            with atomic_path(self._path(name)) as tmp:
                with open(tmp, "wb") as fh:
                    fh.write(MAGIC + digest + name.split("-", 1)[1][:32].encode() + payload)
        except Exception as exc:  # noqa: BLE001 - the cache is an aid: its failure never stops the job
            self._disabled = True
            self.notice(f"the cache folder {self.folder} is not writable ({exc}): going on without the cache")
            return
        self._bound()

    def _bound(self) -> None:
        """Remove the least recently used entries beyond ``max_bytes``."""
        try:
            entries = [(p.stat().st_mtime, p.stat().st_size, p) for p in self.folder.glob("*.pkl")]
        except OSError:
            return
        total = sum(size for _, size, _ in entries)
        for _, size, path in sorted(entries):
            if total <= self.max_bytes:
                break
            try:
                path.unlink()
            except OSError:
                continue
            total -= size

    def size_bytes(self) -> int:
        """Bytes the folder's entries take."""
        return sum(p.stat().st_size for p in self.folder.glob("*.pkl")) if self.folder.exists() else 0

