"""
Reading electronic navigational charts: the only module that touches GDAL.

S-57 ENC cells (``.000`` with their ``.001``... updates, which GDAL applies on
open) and any OGR vector source whose layers are named after S-57 object
classes (GeoPackage, GeoJSON) are read through pyogrio into a :class:`Chart`:
plain shapely geometries in lon/lat with the attributes the planner needs.
"""

from __future__ import annotations

import logging
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.errors import ChartContentError, ChartReadError

log = logging.getLogger(__name__)

#: Structures standing in the water: obstacles kept clear by the hazard clearance (enc-safety.md section 3).
STRUCTURE_CLASSES = (
    "SLCONS", "PONTON", "HULKES", "FLODOC", "DRYDOC", "GATCON", "DAMCON", "DYKCON", "MORFAC", "PILPNT",
    "OFSPLF", "PYLONS", "CRANES", "BCNLAT", "BCNCAR", "BCNISD", "BCNSAW", "BCNSPP",
)
#: Floating marks: passed close, by the smaller buoy clearance.
FLOATING_CLASSES = ("BOYLAT", "BOYCAR", "BOYISD", "BOYSAW", "BOYSPP")
#: Overhead obstructions judged by vertical clearance against the air draft.
OVERHEAD_CLASSES = ("BRIDGE", "CBLOHD", "PIPOHD", "CONVYR")
#: Areas with special conditions (enc-safety.md section 5), judged by an area policy.
AREA_CLASSES = ("RESARE", "MIPARE", "CTNARE", "FSHFAC", "MARCUL", "LOGPON", "TSEZNE", "UNSARE", "TSSLPT")
_COMMON_TEXT = ("OBJNAM", "INFORM", "DATSTA", "DATEND")
#: Object classes read, with the attributes kept for each (numeric or text, as the chart stores them).
OBJECT_CLASSES: Mapping[str, tuple[str, ...]] = {
    "LNDARE": ("OBJNAM",),
    "COALNE": (),
    "DEPARE": ("DRVAL1", "DRVAL2"),
    "DRGARE": ("DRVAL1", "DRVAL2", "OBJNAM"),
    "UWTROC": ("VALSOU", "WATLEV", "QUASOU", "OBJNAM"),
    "WRECKS": ("VALSOU", "WATLEV", "QUASOU", "OBJNAM"),
    "OBSTRN": ("VALSOU", "WATLEV", "QUASOU", "OBJNAM"),
    "SOUNDG": ("DEPTH", "EXPSOU"),
    "M_COVR": ("CATCOV",),
    "M_QUAL": ("CATZOC", "POSACC"),
    **{name: ("CATSLC", "WATLEV", "CATMOR", *_COMMON_TEXT) for name in STRUCTURE_CLASSES},
    **{name: _COMMON_TEXT for name in FLOATING_CLASSES},
    **{name: ("CATBRG", "VERCLR", "VERCCL", "VERCOP", "VERCSA", *_COMMON_TEXT) for name in OVERHEAD_CLASSES},
    **{name: ("RESTRN", "CATREA", "ORIENT", *_COMMON_TEXT) for name in AREA_CLASSES},
}
#: Classes of which at least one must be present for a chart to be usable.
ESSENTIAL_CLASSES = ("LNDARE", "DEPARE", "DRGARE", "M_COVR")
_DSID_FIELDS = ("DSID_DSNM", "DSID_EDTN", "DSID_UPDN", "DSID_AGEN", "DSID_ISDT", "DSID_UADT", "DSID_INTU", "DSPM_CSCL")
_SOURCE_SUFFIXES = (".000", ".gpkg", ".geojson", ".json", ".shp", ".fgb")
#: Open options of the S-57 driver for soundings: one point per sounding with its depth.
_SOUNDG_OPTIONS = {"SPLIT_MULTIPOINT": "ON", "ADD_SOUNDG_DEPTH": "ON"}


@dataclass(frozen=True)
class ChartLayer:
    """All features of one object class: lon/lat geometries and their attributes."""

    object_class: str
    geometries: npt.NDArray[np.object_]
    attributes: Mapping[str, npt.NDArray[np.float64]] = field(default_factory=dict)
    text: Mapping[str, npt.NDArray[np.object_]] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.geometries.size)

    def attribute(self, name: str) -> npt.NDArray[np.float64]:
        """Values of a numeric attribute; NaN where the feature has none."""
        return self.attributes.get(name, np.full(len(self), np.nan))

    def text_attribute(self, name: str) -> npt.NDArray[np.object_]:
        """Values of a text attribute (lists joined by commas); "" where the feature has none."""
        found = self.text.get(name)
        if found is not None:
            return found
        values = self.attributes.get(name)
        if values is None:
            return np.full(len(self), "", dtype=object)
        return np.array(["" if np.isnan(v) else f"{v:g}" for v in values], dtype=object)

    def select(self, keep: npt.NDArray[np.bool_], geometries: npt.NDArray[np.object_] | None = None) -> ChartLayer:
        """The features where ``keep`` is true (optionally with new geometries for them)."""
        return ChartLayer(
            self.object_class,
            self.geometries[keep] if geometries is None else geometries,
            {k: v[keep] for k, v in self.attributes.items()},
            {k: v[keep] for k, v in self.text.items()},
        )

    def of_dimension(self, dim: int) -> ChartLayer:
        """The features whose geometry has dimension ``dim`` (0 point, 1 line, 2 area)."""
        return self.select(shapely.get_dimensions(self.geometries) == dim)


@dataclass(frozen=True)
class CellInfo:
    """
    Identification of one chart source (a cell's DSID record where it has one).

    ``band`` is the intended usage (``DSID_INTU``, 1 overview ... 6 berthing; 0 unknown), ``scale`` the
    compilation scale denominator (``DSPM_CSCL``; 0 unknown), ``issue_date`` the issue date of the last
    update applied (``DSID_ISDT``, CCYYMMDD), ``update_date`` the date the edition was updated to
    (``DSID_UADT``).
    """

    path: str
    driver: str
    name: str = ""
    edition: str = ""
    update: str = ""
    producer: str = ""
    issue_date: str = ""
    band: int = 0
    scale: int = 0
    update_date: str = ""

    @property
    def identified(self) -> bool:
        """Whether the source says its band and scale (a real cell, or a generated chart with a DSID layer)."""
        return self.band > 0 and self.scale > 0


@dataclass(frozen=True)
class Chart:
    """The features of one or more chart sources, merged by object class."""

    layers: Mapping[str, ChartLayer]
    cells: tuple[CellInfo, ...] = ()

    def layer(self, object_class: str) -> ChartLayer:
        """One object class; empty when no source has it."""
        empty = np.empty(0, dtype=object)
        return self.layers.get(object_class, ChartLayer(object_class, empty))

    def counts(self) -> dict[str, int]:
        """Number of features per object class present."""
        return {name: len(layer) for name, layer in sorted(self.layers.items()) if len(layer)}

    def bbox(self) -> tuple[float, float, float, float]:
        """Bounds (west, south, east, north) of all features."""
        geoms = np.concatenate([layer.geometries for layer in self.layers.values()])
        if geoms.size == 0:
            raise ChartContentError("chart has no features")
        return tuple(float(v) for v in shapely.total_bounds(geoms))  # type: ignore[return-value]

    def coverage(self) -> shapely.Geometry:
        """Data extent in lon/lat: M_COVR with CATCOV=1, else the bbox of all features."""
        covr = self.layer("M_COVR").of_dimension(2)
        if len(covr):
            catcov = covr.attribute("CATCOV")
            keep = np.isnan(catcov) | (catcov == 1)
            if keep.any():
                return shapely.union_all(covr.geometries[keep])
        warnings.warn("chart has no M_COVR coverage; using the bbox of its features", stacklevel=2)
        return shapely.box(*self.bbox())

    @classmethod
    def from_geometries(
        cls,
        layers: Mapping[str, Sequence[tuple[shapely.Geometry, Mapping[str, float | str]]]],
        info: CellInfo | None = None,
    ) -> Chart:
        """Build a chart in code: ``{"LNDARE": [(polygon, {}), ...], "DEPARE": [(poly, {"DRVAL1": 5.0})]}``."""
        out: dict[str, ChartLayer] = {}
        for name, feats in layers.items():
            geoms = np.array([g for g, _ in feats], dtype=object)
            attrs: dict[str, npt.NDArray[np.float64]] = {}
            text: dict[str, npt.NDArray[np.object_]] = {}
            for a in OBJECT_CLASSES.get(name, ()):
                values = [p.get(a) for _, p in feats]
                if any(isinstance(v, str) for v in values):
                    text[a] = np.array(["" if v is None else str(v) for v in values], dtype=object)
                else:
                    attrs[a] = np.array([np.nan if v is None else float(v) for v in values], dtype=np.float64)
            out[name] = ChartLayer(name, geoms, attrs, text)
        return cls(out, (info or CellInfo("<memory>", "memory"),))


def find_sources(paths: Iterable[str | Path]) -> list[Path]:
    """Expand files and folders into the chart sources they hold."""
    found: list[Path] = []
    for raw in paths:
        path = Path(raw)
        if not path.exists():
            raise ChartReadError(str(path), "no such file or folder")
        if path.is_dir():
            inner = sorted(p for p in path.rglob("*") if p.suffix.lower() in _SOURCE_SUFFIXES)
            if not inner:
                raise ChartReadError(str(path), "folder holds no .000, .gpkg or .geojson chart")
            found.extend(inner)
        else:
            found.append(path)
    return found


def read_chart(paths: str | Path | Iterable[str | Path]) -> Chart:
    """
    Read one or more chart sources into a :class:`Chart`.

    Parameters
    ----------
    paths
        S-57 ``.000`` files (updates beside them are applied), OGR vector files
        with S-57 object-class layers, or folders holding either.

    Raises
    ------
    ChartReadError
        A path is missing, unreadable, truncated or not a vector source.
    ChartContentError
        None of the sources holds land, depth areas or coverage.
    """
    items = [paths] if isinstance(paths, (str, Path)) else list(paths)
    sources = find_sources(items)
    merged: dict[str, list[ChartLayer]] = {}
    cells = []
    for source in sources:
        layers, info = _read_source(source)
        cells.append(info)
        for name, layer in layers.items():
            merged.setdefault(name, []).append(layer)
    chart = Chart({name: _concat(name, parts) for name, parts in merged.items()}, tuple(cells))
    if not any(len(chart.layer(c)) for c in ESSENTIAL_CLASSES):
        names = ", ".join(str(s) for s in sources)
        raise ChartContentError(f"{names}: no LNDARE, DEPARE, DRGARE or M_COVR features; not a navigational chart")
    return chart


def _read_source(path: Path) -> tuple[dict[str, ChartLayer], CellInfo]:
    import pyogrio
    import pyogrio.errors

    try:
        listed = pyogrio.list_layers(path)
        info = pyogrio.read_info(path, layer=str(listed[0][0])) if len(listed) else {}
        names = {str(row[0]) for row in listed}
        wanted = [(name, attrs) for name, attrs in OBJECT_CLASSES.items() if name in names]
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
            str(c): "" if not len(d) or d[0] is None else str(d[0])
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
    )


def _whole(text: str) -> int:
    try:
        return int(float(text))
    except ValueError:
        return 0


def _concat(name: str, parts: list[ChartLayer]) -> ChartLayer:
    geoms = np.concatenate([p.geometries for p in parts])
    keys = sorted({k for p in parts for k in p.attributes})
    attrs = {k: np.concatenate([p.attribute(k) for p in parts]) for k in keys}
    text_keys = sorted({k for p in parts for k in p.text} - set(keys))
    text = {k: np.concatenate([p.text_attribute(k) for p in parts]) for k in text_keys}
    return ChartLayer(name, geoms, attrs, text)
