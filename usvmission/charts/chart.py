"""
Chart values: the features of one or more chart sources by S-57 object class, and what identifies each cell.

Plain shapely geometries in lon/lat with numeric and text attributes; no GDAL here (reading is
:mod:`usvmission.charts.reader`'s job).
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
import shapely

from usvmission.errors import ChartContentError
from usvmission.once import once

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
    coverage_km2: float = 0.0
    #: S-57 VERDAT codes of the soundings' datum (``DSPM_SDAT``: 12 MLLW, 23 LAT) and of the heights and
    #: clearances' (``DSPM_VDAT``: 16 MHW); 0 unknown.
    sounding_datum: int = 0
    vertical_datum: int = 0

    @property
    def identified(self) -> bool:
        """Whether the source says its band and scale (a real cell, or a generated chart with a DSID layer)."""
        return self.band > 0 and self.scale > 0


@dataclass(frozen=True)
class Chart:
    """
    The features of one or more chart sources, merged by object class.

    Attributes
    ----------
    cells
        The cells whose features are used (best first when quilted).
    notes
        What a navigator should hear about the sources: duplicates dropped, update gaps, old editions.
    regions
        Where each of ``cells`` governs (lon/lat), when the chart was quilted from several.
    extent
        The union of the cells' coverage, when quilted (else computed from ``M_COVR``).
    """

    layers: Mapping[str, ChartLayer]
    cells: tuple[CellInfo, ...] = ()
    notes: tuple[str, ...] = ()
    regions: tuple[shapely.Geometry, ...] = ()
    extent: shapely.Geometry | None = None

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
        if self.extent is not None:
            return self.extent
        return self._own_coverage

    @once
    def _own_coverage(self) -> shapely.Geometry:
        covr = self.layer("M_COVR").of_dimension(2)
        if len(covr):
            catcov = covr.attribute("CATCOV")
            keep = np.isnan(catcov) | (catcov == 1)
            if keep.any():
                return shapely.union_all(covr.geometries[keep])
        warnings.warn("chart has no M_COVR coverage; using the bbox of its features", stacklevel=2)
        return shapely.box(*self.bbox())

    def adding(self, object_class: str, feats: Sequence[tuple[shapely.Geometry, Mapping[str, float | str]]]) -> Chart:
        """
        This chart with more features of one class (lon/lat geometries with their attributes): a user's no-go area
        as an entry-prohibited ``RESARE``. The cells, notes and coverage are this chart's.
        """
        if not feats:
            return self
        old = self.layer(object_class)
        new = Chart.from_geometries({object_class: feats}).layer(object_class)
        attrs = {k: np.concatenate([old.attribute(k), new.attribute(k)]) for k in {*old.attributes, *new.attributes}}
        text = {k: np.concatenate([old.text_attribute(k), new.text_attribute(k)]) for k in {*old.text, *new.text}}
        merged = ChartLayer(object_class, np.concatenate([old.geometries, new.geometries]), attrs, text)
        return Chart({**self.layers, object_class: merged}, self.cells, self.notes, self.regions, self.coverage())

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
