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

from importlib.metadata import PackageNotFoundError, version

from usvmission.charts.chart import Chart
from usvmission.charts.reader import read_chart
from usvmission.errors import UsvMissionError
from usvmission.grid.hexgrid import HexGrid
from usvmission.grid.model import Model, build_model
from usvmission.units import HexSide, parse_hex_side
from usvmission.vessel import VesselProfile

try:
    __version__ = version("usvmission")
except PackageNotFoundError:  # pragma: no cover - running from a source tree without installing
    __version__ = "0.0.0+unknown"
__all__ = ["Chart", "HexGrid", "HexSide", "Model", "UsvMissionError", "VesselProfile", "build_model", "parse_hex_side", "read_chart", "__version__"]
