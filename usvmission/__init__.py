"""usvmission: safe global paths for unmanned surface vessels from S-57 charts, as MAVLink missions."""

from __future__ import annotations

from .chart import Chart, read_chart
from .errors import UsvMissionError
from .hexgrid import HexGrid
from .model import Model, build_model
from .units import HexSide, parse_hex_side
from .vessel import VesselProfile

__version__ = "0.1.0"
__all__ = ["Chart", "HexGrid", "HexSide", "Model", "UsvMissionError", "VesselProfile", "build_model", "parse_hex_side", "read_chart", "__version__"]
