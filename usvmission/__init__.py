"""
usvmission: safe global paths for unmanned surface vessels from S-57 charts, as MAVLink missions.

The pipeline is in the subpackages: ``charts`` (reading cells, navigable water) -> ``grid`` (the hex
environment model) -> ``routing`` (search, smoothing, turns, the cost network) -> ``tour`` (ordering the
task points) -> ``mission`` (MAVLink missions and their files) -> ``vehicle`` (the link, upload, start,
monitor); ``sim`` (simulated boat), ``output`` (pictures, reports) and ``cli`` (the command line) sit at
the edges. Left at the top: what every layer shares (``errors``, ``units``, ``geo``, ``vessel``,
``atomic``), the mission ``spec`` and the ``planner`` facade.
"""

from __future__ import annotations

import importlib
from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from usvmission.charts.chart import Chart
    from usvmission.charts.reader import read_chart
    from usvmission.errors import UsvMissionError
    from usvmission.grid.hexgrid import HexGrid
    from usvmission.grid.model import Model, build_model
    from usvmission.units import HexSide, parse_hex_side
    from usvmission.vessel import VesselProfile

#: Names imported on first use, so ``usvmission --version`` and ``--help`` need no numba, GDAL or shapely.
_LAZY = {"Chart": "usvmission.charts.chart", "read_chart": "usvmission.charts.reader",
         "UsvMissionError": "usvmission.errors", "HexGrid": "usvmission.grid.hexgrid", "Model": "usvmission.grid.model",
         "build_model": "usvmission.grid.model", "HexSide": "usvmission.units", "parse_hex_side": "usvmission.units",
         "VesselProfile": "usvmission.vessel"}

try:
    __version__ = version("usvmission")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without installing
    __version__ = "0.0.0+unknown"
__all__ = ["Chart", "HexGrid", "HexSide", "Model", "UsvMissionError", "VesselProfile", "build_model", "parse_hex_side", "read_chart", "__version__"]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(importlib.import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'usvmission' has no attribute {name!r}")
