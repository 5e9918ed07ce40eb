"""
Reading electronic navigational charts: the only module that touches GDAL.

S-57 ENC cells (``.000`` with their ``.001``... updates, which GDAL applies on
open) and any OGR vector source whose layers are named after S-57 object
classes (GeoPackage, GeoJSON) are read through pyogrio into a :class:`Chart`:
plain shapely geometries in lon/lat with the attributes the planner needs.
"""

from __future__ import annotations

import logging
import warnings
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.errors import ChartContentError, ChartReadError

log = logging.getLogger(__name__)

#: Object classes read, with the attributes kept for each.
OBJECT_CLASSES: Mapping[str, tuple[str, ...]] = {
    "LNDARE": (),
    "COALNE": (),
    "DEPARE": ("DRVAL1", "DRVAL2"),
    "DRGARE": ("DRVAL1", "DRVAL2"),
    "UWTROC": ("VALSOU",),
    "WRECKS": ("VALSOU",),
    "OBSTRN": ("VALSOU",),
    "M_COVR": ("CATCOV",),
}
#: Classes of which at least one must be present for a chart to be usable.
ESSENTIAL_CLASSES = ("LNDARE", "DEPARE", "DRGARE", "M_COVR")
_DSID_FIELDS = ("DSID_DSNM", "DSID_EDTN", "DSID_UPDN", "DSID_AGEN", "DSID_ISDT", "DSID_UADT")
_SOURCE_SUFFIXES = (".000", ".gpkg", ".geojson", ".json", ".shp", ".fgb")


@dataclass(frozen=True)
class ChartLayer:
    """All features of one object class: lon/lat geometries and their attributes."""

    object_class: str
    geometries: npt.NDArray[np.object_]
    attributes: Mapping[str, npt.NDArray[np.float64]] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.geometries.size)

    def attribute(self, name: str) -> npt.NDArray[np.float64]:
        """Values of a numeric attribute; NaN where the feature has none."""
        return self.attributes.get(name, np.full(len(self), np.nan))

    def of_dimension(self, dim: int) -> ChartLayer:
        """The features whose geometry has dimension ``dim`` (0 point, 1 line, 2 area)."""
        keep = shapely.get_dimensions(self.geometries) == dim
        return ChartLayer(
            self.object_class,
            self.geometries[keep],
            {k: v[keep] for k, v in self.attributes.items()},
        )


@dataclass(frozen=True)
class CellInfo:
    """Identification of one chart source (a cell's DSID record where it has one)."""

    path: str
    driver: str
    name: str = ""
    edition: str = ""
    update: str = ""
    producer: str = ""
    issue_date: str = ""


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
        layers: Mapping[str, Sequence[tuple[shapely.Geometry, Mapping[str, float]]]],
    ) -> Chart:
        """Build a chart in code: ``{"LNDARE": [(polygon, {}), ...], "DEPARE": [(poly, {"DRVAL1": 5.0})]}``."""
        out: dict[str, ChartLayer] = {}
        for name, feats in layers.items():
            geoms = np.array([g for g, _ in feats], dtype=object)
            attrs = {
                a: np.array([float(p.get(a, np.nan)) for _, p in feats], dtype=np.float64)
                for a in OBJECT_CLASSES.get(name, ())
            }
            out[name] = ChartLayer(name, geoms, attrs)
        return cls(out, (CellInfo("<memory>", "memory"),))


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
        layers = {
            name: _read_layer(path, name, attrs) for name, attrs in OBJECT_CLASSES.items() if name in names
        }
        cell = _cell_info(path, str(info.get("driver", "")), names)
    except (pyogrio.errors.DataSourceError, pyogrio.errors.DataLayerError, RuntimeError) as exc:
        reason = str(exc).split(";")[0].strip().replace(f"'{path}' ", "")
        raise ChartReadError(str(path), reason) from None
    return layers, cell


def _read_layer(path: Path, name: str, attrs: tuple[str, ...]) -> ChartLayer:
    import pyogrio

    fields = [str(f) for f in pyogrio.read_info(path, layer=name)["fields"]]
    columns = [a for a in attrs if a in fields]
    meta, _, wkb, values = pyogrio.raw.read(path, layer=name, columns=columns)
    crs = meta.get("crs")
    if crs not in (None, "EPSG:4326", "OGC:CRS84"):
        log.warning("%s layer %s has CRS %s; treated as lon/lat", path, name, crs)
    if wkb is None:
        geoms = np.empty(0, dtype=object)
    else:
        geoms = shapely.from_wkb(wkb)
    keep = ~shapely.is_missing(geoms) & ~shapely.is_empty(geoms)
    geoms = shapely.force_2d(geoms[keep])
    table = {}
    for col, vals in zip(meta["fields"], values):
        arr = np.array([np.nan if v is None else v for v in vals], dtype=np.float64)
        table[str(col)] = arr[keep]
    return ChartLayer(name, np.asarray(geoms, dtype=object), table)


def _cell_info(path: Path, driver: str, names: set[str]) -> CellInfo:
    import pyogrio

    values: dict[str, str] = {}
    if "DSID" in names:
        fields = [str(f) for f in pyogrio.read_info(path, layer="DSID")["fields"]]
        cols = [f for f in _DSID_FIELDS if f in fields]
        meta, _, _, data = pyogrio.raw.read(path, layer="DSID", columns=cols, read_geometry=False)
        values = {str(c): "" if d[0] is None else str(d[0]) for c, d in zip(meta["fields"], data) if len(d)}
    return CellInfo(
        path=str(path),
        driver=driver,
        name=values.get("DSID_DSNM", path.name),
        edition=values.get("DSID_EDTN", ""),
        update=values.get("DSID_UPDN", ""),
        producer=values.get("DSID_AGEN", ""),
        issue_date=values.get("DSID_UADT", "") or values.get("DSID_ISDT", ""),
    )


def _concat(name: str, parts: list[ChartLayer]) -> ChartLayer:
    geoms = np.concatenate([p.geometries for p in parts])
    keys = sorted({k for p in parts for k in p.attributes})
    attrs = {k: np.concatenate([p.attribute(k) for p in parts]) for k in keys}
    return ChartLayer(name, geoms, attrs)
