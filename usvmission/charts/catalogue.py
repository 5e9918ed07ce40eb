"""
Which chart files to read: exchange sets, folders, update files, editions and age.

* An **exchange set** is a folder with ``CATALOG.031`` (ISO/IEC 8211, one ``CATD``
  record per file: name, implementation, bounding box, CRC). Its ``.000`` cells
  are read as the catalogue lists them, each file's CRC checked where the
  catalogue gives one (S-57 uses the CRC-32 of zlib); a mismatch or a listed cell
  that is missing is an error naming the file.
* A **folder** without a catalogue is scanned for ``.000`` cells only (not for
  ``.json`` or other files in sub-folders); a folder with no cell at all may hold
  generated charts (``.gpkg``, ``.geojson``) at its top level.
* **Updates** ``.001``, ``.002``... beside a ``.000`` are applied by GDAL in order,
  and GDAL stops silently at a missing number; a gap is therefore an error naming
  the missing file, or with ``allow_update_gap`` a note saying which updates are used.
* **Editions**: a cell name seen twice (the same file twice, or two editions) counts
  once, the newest edition and update winning, with a note on what was dropped.
* **Age**: a cell issued more than ``max_age_years`` ago gets a note.

No GDAL here: :mod:`usvmission.charts.reader` reads the files this module picks.
"""

from __future__ import annotations

import datetime as dt
import re
import zlib
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from usvmission.charts.chart import CellInfo
from usvmission.errors import ChartReadError

GENERATED_SUFFIXES = (".gpkg", ".geojson", ".json", ".fgb", ".shp")
CATALOGUE_NAME = "CATALOG.031"
_UPDATE = re.compile(r"^\.(\d{3})$")


@dataclass(frozen=True)
class CatalogueEntry:
    """One ``CATD`` record of an exchange set's catalogue."""

    file: str
    implementation: str
    bbox: tuple[float, float, float, float] | None
    crc: int | None


def _records(data: bytes, path: Path) -> Iterable[dict[str, bytes]]:
    """The fields of each ISO 8211 record (leader, directory, field area)."""
    pos = 0
    while pos + 24 <= len(data):
        leader = data[pos : pos + 24]
        try:
            length, base = int(leader[0:5]), int(leader[12:17])
            size_len, size_pos, size_tag = int(leader[20:21]), int(leader[21:22]), int(leader[23:24])
        except ValueError:
            raise ChartReadError(str(path), f"not an ISO 8211 catalogue (bad record leader at byte {pos})") from None
        record = data[pos : pos + length]
        if length < 24 or len(record) < length:
            raise ChartReadError(str(path), f"truncated catalogue record at byte {pos}")
        fields: dict[str, bytes] = {}
        d = 24
        step = size_tag + size_len + size_pos
        if min(size_tag, size_len, size_pos) < 1:
            raise ChartReadError(str(path), f"not an ISO 8211 catalogue (bad entry map at byte {pos})")
        while d < len(record) and record[d] != 0x1E:
            entry = record[d : d + step]
            tag = entry[:size_tag].decode("ascii", "replace")
            try:
                flen = int(entry[size_tag : size_tag + size_len])
                fpos = int(entry[size_tag + size_len : step])
            except ValueError:
                raise ChartReadError(str(path), f"damaged catalogue directory at byte {pos + d}") from None
            fields[tag] = record[base + fpos : base + fpos + flen]
            d += step
        if leader[6:7] != b"L":  # the first record describes the fields (DDR); data records follow
            yield fields
        pos += length


def _number(text: bytes) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def read_catalogue(path: Path) -> list[CatalogueEntry]:
    """
    The entries of an exchange set's ``CATALOG.031``.

    Raises
    ------
    ChartReadError
        The file is unreadable or not an ISO 8211 catalogue with CATD records.
    """
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ChartReadError(str(path), exc.strerror or "unreadable") from None
    out = []
    for fields in _records(data, path):
        catd = fields.get("CATD")
        if catd is None:
            continue
        body = catd.rstrip(b"\x1e")[12:]  # after RCNM (2) and RCID (10)
        parts = body.split(b"\x1f", 3)
        if len(parts) < 4:
            raise ChartReadError(str(path), "a CATD record has too few subfields")
        name, _, _, tail = parts
        impl, rest = tail[:3], tail[3:].split(b"\x1f")
        rest += [b""] * (6 - len(rest))
        lat_s, lon_w, lat_n, lon_e = (_number(v) for v in rest[:4])
        crcs = rest[4]
        bbox = (lon_w, lat_s, lon_e, lat_n) if None not in (lon_w, lat_s, lon_e, lat_n) else None
        crc = int(crcs, 16) if crcs.strip() and re.fullmatch(rb"[0-9A-Fa-f]{1,8}", crcs.strip()) else None
        out.append(CatalogueEntry(name.decode("latin-1").replace("\\", "/"), impl.decode("latin-1"), bbox, crc))  # type: ignore[arg-type]
    if not out:
        raise ChartReadError(str(path), "no CATD records: not an S-57 exchange set catalogue")
    return out


def exchange_set_cells(catalogue: Path) -> list[Path]:
    """
    The ``.000`` cells an exchange set's catalogue lists, each CRC-checked.

    Raises
    ------
    ChartReadError
        A listed cell is missing, or its CRC differs from the catalogue's.
    """
    root = catalogue.parent
    cells = []
    for entry in read_catalogue(catalogue):
        if not entry.file.upper().endswith(".000"):
            continue
        path = root / entry.file
        if not path.exists():
            match = [p for p in root.rglob(Path(entry.file).name)]
            if not match:
                raise ChartReadError(str(path), f"listed in {catalogue} but missing")
            path = match[0]
        if entry.crc is not None:
            found = zlib.crc32(path.read_bytes()) & 0xFFFFFFFF
            if found != entry.crc:
                raise ChartReadError(str(path), f"CRC {found:08X} differs from {entry.crc:08X} in {catalogue}: "
                                                "the file is damaged or not the one catalogued")
        cells.append(path)
    return cells


def update_files(cell: Path) -> list[int]:
    """The update numbers present beside a ``.000`` cell."""
    found = []
    for p in cell.parent.glob(cell.stem + ".*"):
        m = _UPDATE.match(p.suffix)
        if m and int(m.group(1)) > 0 and p.stem == cell.stem:
            found.append(int(m.group(1)))
    return sorted(found)


def check_updates(cell: Path, allow_gap: bool = False) -> str | None:
    """
    A gap in the update numbers beside ``cell``: an error, or with ``allow_gap`` a note.

    Raises
    ------
    ChartReadError
        An update number is missing (GDAL would stop there and skip every later update).
    """
    numbers = update_files(cell)
    missing = [k for k in range(1, max(numbers, default=0) + 1) if k not in numbers]
    if not missing:
        return None
    first = missing[0]
    gone = cell.with_suffix(f".{first:03d}")
    later = [k for k in numbers if k > first]
    text = (f"{gone.name} is missing beside {cell.name}: GDAL stops at the gap, so updates "
            f"{', '.join(f'.{k:03d}' for k in later)} would not be applied")
    if not allow_gap:
        raise ChartReadError(str(gone), f"missing update; {text} (use --allow-update-gap to plan with the "
                                        f"updates before it)")
    return f"{text}; planning with updates up to .{first - 1:03d}"


def find_cells(paths: Iterable[str | Path]) -> tuple[list[Path], list[str]]:
    """
    Expand files, folders and exchange sets into the chart files to read (each once), with notes on repeats.

    Raises
    ------
    ChartReadError
        A path is missing, a folder holds no chart, or an exchange set is damaged.
    """
    found: list[Path] = []
    notes: list[str] = []
    for raw in paths:
        path = Path(raw)
        if not path.exists():
            raise ChartReadError(str(path), "no such file or folder")
        if path.is_file():
            found.extend(exchange_set_cells(path) if path.name.upper() == CATALOGUE_NAME else [path])
            continue
        catalogues = sorted(p for p in path.rglob("*") if p.name.upper() == CATALOGUE_NAME)
        listed: set[Path] = set()
        for cat in catalogues:
            cells = exchange_set_cells(cat)
            found.extend(cells)
            listed |= {c.resolve() for c in cells}
        # every cell in the folder counts, catalogued or not: a loose cell beside an exchange set may be the most
        # detailed one there (its shoals must not be dropped unseen); the same cell twice is settled by edition
        cells = sorted(p for p in path.rglob("*") if p.suffix.lower() == ".000" and p.is_file()
                       and p.resolve() not in listed)
        for cell in cells:
            inside = [c.parent for c in catalogues if c.parent in cell.parents]
            if inside:
                notes.append(f"{cell.name} is in the exchange set {inside[0]} but not listed in its {CATALOGUE_NAME}: "
                             "read as a loose cell (no CRC to check it by)")
        if catalogues or cells:
            found.extend(cells)
            continue
        if not cells:
            cells = sorted(p for p in path.iterdir() if p.suffix.lower() in GENERATED_SUFFIXES and p.is_file())
        if not cells:
            raise ChartReadError(str(path), "folder holds no .000 cell, CATALOG.031 exchange set, .gpkg or .geojson chart")
        found.extend(cells)
    unique: dict[tuple[Path, ...], Path] = {}
    for p in found:
        updates = [p.with_suffix(f".{k:03d}").resolve() for k in update_files(p)] if p.suffix.lower() == ".000" else []
        first = unique.setdefault((p.resolve(), *updates), p)
        if first is not p:
            notes.append(f"{p.name} given twice ({first} and {p} are the same file): read once")
    return list(unique.values()), sorted(set(notes))


def _edition_key(info: CellInfo) -> tuple[int, int, str]:
    def whole(text: str) -> int:
        try:
            return int(float(text))
        except ValueError:
            return -1

    return whole(info.edition), whole(info.update), info.issue_date


def newest_editions(cells: Sequence[CellInfo]) -> tuple[list[int], list[str]]:
    """Indices of the cells to keep (one per cell name, the newest edition and update) and notes on the rest."""
    by_name: dict[str, list[int]] = {}
    for k, info in enumerate(cells):
        key = info.name if info.identified or info.driver == "S57" else info.path
        by_name.setdefault(key, []).append(k)
    keep, notes = [], []
    for name, idx in by_name.items():
        best = max(idx, key=lambda k: (_edition_key(cells[k]), -k))
        keep.append(best)
        for k in idx:
            if k == best:
                continue
            a, b = cells[best], cells[k]
            same = Path(a.path).resolve() == Path(b.path).resolve() and _edition_key(a) == _edition_key(b)
            notes.append(f"{name} given twice: " + ("read once" if same else
                         f"using {a.path} (edition {a.edition}, update {a.update}); dropped {b.path} "
                         f"(edition {b.edition}, update {b.update})"))
    return sorted(keep), notes


def age_notes(cells: Sequence[CellInfo], today: dt.date | None = None, max_age_years: float = 2.0) -> list[str]:
    """A note for each cell issued more than ``max_age_years`` before ``today``."""
    today = today or dt.date.today()
    notes = []
    for info in cells:
        text = info.issue_date
        if not (len(text) == 8 and text.isdigit()):
            continue
        try:
            issued = dt.date(int(text[:4]), int(text[4:6]), int(text[6:]))
        except ValueError:
            continue
        years = (today - issued).days / 365.25
        if years > max_age_years:
            notes.append(f"{info.name} (edition {info.edition}, update {info.update or 0}) was issued {issued.isoformat()}, "
                         f"{years:.1f} years ago: check for a newer edition or updates before you sail")
    return notes
