"""
Reading electronic navigational charts: the only module that touches GDAL (it also writes the
GeoPackage outputs of big grids, :func:`write_vector_layer`).

S-57 ENC cells (``.000`` with their ``.001``... updates, which GDAL applies on
open) and any OGR vector source whose layers are named after S-57 object
classes (GeoPackage, GeoJSON) are read through pyogrio into a :class:`Chart`:
plain shapely geometries in lon/lat with the attributes the planner needs.
"""

from __future__ import annotations

import datetime as dt
import logging
import os
import warnings
from collections.abc import Iterable, Mapping
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.charts.catalogue import (
    age_notes,
    check_updates,
    find_cells,
    newest_editions,
)
from usvmission.charts.chart import (
    ESSENTIAL_CLASSES,
    OBJECT_CLASSES,
    CellInfo,
    Chart,
    ChartLayer,
)
from usvmission.charts.quilt import merge, quilt
from usvmission.errors import ChartContentError, ChartReadError
from usvmission.geo import geodesic_area_km2

log = logging.getLogger(__name__)

_DSID_FIELDS = ("DSID_DSNM", "DSID_EDTN", "DSID_UPDN", "DSID_AGEN", "DSID_ISDT", "DSID_UADT", "DSID_INTU", "DSPM_CSCL",
                "DSPM_SDAT", "DSPM_VDAT")
#: Open options of the S-57 driver for soundings: one point per sounding with its depth.
_SOUNDG_OPTIONS = {"SPLIT_MULTIPOINT": "ON", "ADD_SOUNDG_DEPTH": "ON"}


def read_cell(path: Path, classes: Mapping[str, tuple[str, ...]] = OBJECT_CLASSES) -> Chart:
    """
    One chart source as a :class:`Chart` of its own (its cell's identification and coverage area included).

    Raises
    ------
    ChartReadError
        The file is unreadable, truncated or not a vector source.
    """
    log_file = _gdal_log()
    start = log_file.stat().st_size if log_file is not None and log_file.exists() else 0
    layers, info = _read_source(path, classes)
    chart = Chart(layers, (info,), notes=_gdal_notes(path, log_file, start))
    if any(len(chart.layer(c)) for c in ESSENTIAL_CLASSES):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            info = replace(info, coverage_km2=round(geodesic_area_km2(chart.coverage()), 3))
    return replace(chart, cells=(info,))


def read_chart(
    paths: str | Path | Iterable[str | Path],
    allow_update_gap: bool = False,
    quilting: bool = True,
    max_age_years: float = 2.0,
    today: dt.date | None = None,
    classes: Mapping[str, tuple[str, ...]] = OBJECT_CLASSES,
) -> Chart:
    """
    Read cells, folders and exchange sets into one :class:`Chart`, quilted by scale.

    Parameters
    ----------
    paths
        S-57 ``.000`` files (updates beside them are applied), exchange sets (a folder
        with ``CATALOG.031``, or the catalogue itself), folders of cells, or generated
        charts (GeoPackage, GeoJSON with S-57 object-class layers).
    allow_update_gap
        Plan with the updates before a gap in the update numbers (with a note) instead of refusing.
    quilting
        Use each cell only where no more detailed cell has coverage (the default); False merges all.
    max_age_years
        Cells issued longer ago get a note.
    classes
        The object classes to read, with their attributes.

    Raises
    ------
    ChartReadError
        A path is missing, unreadable, truncated, not a vector source, an update is missing, or an
        exchange set's CRC does not match.
    ChartContentError
        None of the sources holds land, depth areas or coverage.
    """
    items = [paths] if isinstance(paths, (str, Path)) else list(paths)
    sources, notes = find_cells(items)
    notes += [n for n in (check_updates(s, allow_update_gap) for s in sources if s.suffix.lower() == ".000") if n]
    charts = [read_cell(s, classes) for s in sources]
    for source, chart in zip(sources, charts):
        if not any(len(chart.layer(c)) for c in ESSENTIAL_CLASSES):
            raise ChartContentError(f"{source}: no LNDARE, DEPARE, DRGARE or M_COVR features; not a navigational chart")
    keep, dropped = newest_editions([c.cells[0] for c in charts])
    charts = [charts[k] for k in keep]
    notes += dropped + age_notes([c.cells[0] for c in charts], today, max_age_years)
    chart = quilt(charts) if quilting else merge(charts)
    return replace(chart, notes=tuple(notes) + chart.notes)


_GDAL_LOG: list[Path | None] = []


def _gdal_log() -> Path | None:
    """
    Where GDAL's own messages go: a file of this process's, read back into chart notes.

    pyogrio turns GDAL's warnings into Python warnings in the thread that imported it only; the layers are read
    on worker threads, where GDAL's default handler would print ``Warning 1: ...`` straight onto the user's
    terminal. GDAL's ``CPL_LOG`` sends that handler to a file instead (it is read once, at GDAL's first message,
    so it is set before any read).
    """
    if not _GDAL_LOG:
        import atexit
        import tempfile

        import pyogrio

        path: Path | None = Path(tempfile.gettempdir()) / f"usvmission-gdal-{os.getpid()}.log"
        try:
            pyogrio.set_gdal_config_options({"CPL_LOG": str(path)})
            atexit.register(lambda p=path: p.unlink(missing_ok=True))  # type: ignore[misc]
        except Exception:  # noqa: BLE001 - without the option GDAL prints as before
            path = None
        _GDAL_LOG.append(path)
    return _GDAL_LOG[0]


def _gdal_notes(path: Path, log_file: Path | None, start: int) -> tuple[str, ...]:
    """GDAL's messages written while ``path`` was read, as chart notes (each once)."""
    if log_file is None or not log_file.exists():
        return ()
    with open(log_file, encoding="utf-8", errors="replace") as fh:
        fh.seek(start)
        text = fh.read()
    out: list[str] = []
    for line in text.splitlines():
        line = line.strip()
        if not line:
            continue
        msg = line.split(":", 1)[1].strip() if line.split(":", 1)[0].startswith(("Warning", "ERROR")) else line
        note = f"GDAL, reading {path.name}: {msg[:300]}"
        if note not in out:
            out.append(note)
    return tuple(out)


def _read_source(path: Path, classes: Mapping[str, tuple[str, ...]]) -> tuple[dict[str, ChartLayer], CellInfo]:
    import pyogrio
    import pyogrio.errors

    try:
        listed = pyogrio.list_layers(path)
        info = pyogrio.read_info(path, layer=str(listed[0][0])) if len(listed) else {}
        names = {str(row[0]) for row in listed}
        wanted = [(name, attrs) for name, attrs in classes.items() if name in names]
        with ThreadPoolExecutor(min(4, os.cpu_count() or 1)) as pool:  # GDAL reads release the GIL
            read = list(pool.map(lambda item: _read_layer(path, *item), wanted))
        layers = {layer.object_class: layer for layer in read}
        cell = _cell_info(path, str(info.get("driver", "")), names)
    except (pyogrio.errors.DataSourceError, pyogrio.errors.DataLayerError, RuntimeError) as exc:
        reason = str(exc).split(";")[0].strip().replace(f"'{path}' ", "")
        raise ChartReadError(str(path), reason) from None
    return layers, cell


def _read_layer(path: Path, name: str, attrs: tuple[str, ...]) -> ChartLayer:
    import pyogrio

    options = _SOUNDG_OPTIONS if name == "SOUNDG" else {}
    meta, _, wkb, values = pyogrio.raw.read(path, layer=name, **options)
    crs = meta.get("crs")
    if crs not in (None, "EPSG:4326", "OGC:CRS84"):
        log.warning("%s layer %s has CRS %s; treated as lon/lat", path, name, crs)
    geoms = np.empty(0, dtype=object) if wkb is None else shapely.from_wkb(wkb)
    keep = ~shapely.is_missing(geoms) & ~shapely.is_empty(geoms)
    geoms = shapely.force_2d(geoms[keep])
    numbers: dict[str, npt.NDArray[np.float64]] = {}
    text: dict[str, npt.NDArray[np.object_]] = {}
    for col, vals in zip(meta["fields"], values):
        col = str(col)
        if col not in attrs:
            continue
        if vals.dtype.kind in "iufb":
            numbers[col] = vals.astype(np.float64)[keep]
            continue
        parsed = [_as_value(v) for v in vals[keep]]
        if all(v is None or isinstance(v, float) for v in parsed):
            numbers[col] = np.array([np.nan if v is None else v for v in parsed], dtype=np.float64)
        else:
            text[col] = np.array(["" if v is None else str(v) for v in parsed], dtype=object)
    return ChartLayer(name, np.asarray(geoms, dtype=object), numbers, text)


def _as_value(value: object) -> float | str | None:
    """A field value as a float, a text (lists joined by commas) or None."""
    if value is None:
        return None
    if isinstance(value, np.ndarray):
        return ",".join(str(v) for v in value.tolist())
    if isinstance(value, (int, float, np.integer, np.floating)):
        return float(value)
    text = str(value)
    if text == "":
        return None
    try:
        return float(text)
    except ValueError:
        return text


def _cell_info(path: Path, driver: str, names: set[str]) -> CellInfo:
    import pyogrio

    values: dict[str, str] = {}
    if "DSID" in names:
        meta, _, _, data = pyogrio.raw.read(path, layer="DSID", read_geometry=False)
        values = {
            str(c): "" if not len(d) or d[0] is None else _text(d[0])
            for c, d in zip(meta["fields"], data)
            if str(c) in _DSID_FIELDS
        }
    return CellInfo(
        path=str(path),
        driver=driver,
        name=values.get("DSID_DSNM", "") or path.name,
        edition=values.get("DSID_EDTN", ""),
        update=values.get("DSID_UPDN", ""),
        producer=values.get("DSID_AGEN", ""),
        issue_date=values.get("DSID_ISDT", "") or values.get("DSID_UADT", ""),
        band=_whole(values.get("DSID_INTU", "")),
        scale=_whole(values.get("DSPM_CSCL", "")),
        update_date=values.get("DSID_UADT", ""),
        sounding_datum=_whole(values.get("DSPM_SDAT", "")),
        vertical_datum=_whole(values.get("DSPM_VDAT", "")),
    )


def _text(value: object) -> str:
    """A DSID value as text: whole numbers without a decimal point (a generated chart may store numbers)."""
    if isinstance(value, (float, np.floating)) and float(value).is_integer():
        return str(int(value))
    return str(value)


def _whole(text: str) -> int:
    try:
        return int(float(text))
    except ValueError:
        return 0


def write_vector_layer(
    path: Path, layer: str, wkb: npt.NDArray[np.object_], fields: Mapping[str, npt.NDArray[Any]], append: bool = False,
) -> None:
    """
    Write (or append) features to a GeoPackage layer in lon/lat: GDAL's writing lives here too.

    Raises
    ------
    ChartReadError
        GDAL cannot write the file.
    """
    import pyogrio.errors
    import pyogrio.raw

    try:
        pyogrio.raw.write(str(path), wkb, list(fields.values()), list(fields), layer=layer, driver="GPKG",
                          geometry_type="Polygon", crs="EPSG:4326", append=append)
    except (pyogrio.errors.DataSourceError, pyogrio.errors.DataLayerError, RuntimeError) as exc:
        raise ChartReadError(str(path), f"cannot write: {str(exc).splitlines()[0]}") from None
