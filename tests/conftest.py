"""Shared fixtures: the real charts in ../shared/charts, the demo chart, small in-code charts."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED_CHARTS = ROOT.parent / "shared" / "charts"
DEMO_CHART = ROOT / "charts" / "demo"
REAL_CELLS = ["US5AK3MM.000", "US5OH10M.000", "US4MD81M.000", "US5WA22M.000", "GB5X01SW.000"]


def shared_cell(name: str) -> Path:
    """Path of a real cell; skips (or fails in CI) when ../shared is absent."""
    path = SHARED_CHARTS / name
    if not path.exists():
        if os.environ.get("USVMISSION_REQUIRE_SHARED"):
            pytest.fail(f"{path} is missing: CI needs ../shared/charts beside the clone")
        pytest.skip(f"{path} not found: the real ENC cells live in ../shared/charts beside the clone")
    return path


@pytest.fixture(scope="session")
def demo_chart():  # type: ignore[no-untyped-def]
    from usvmission.charts.reader import read_chart

    return read_chart(DEMO_CHART)


@pytest.fixture(scope="session")
def demo_model_deg(demo_chart):  # type: ignore[no-untyped-def]
    from usvmission.grid.model import build_model
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    return build_model(demo_chart, VesselProfile(), parse_hex_side("0.002 deg"))


@pytest.fixture(scope="session")
def demo_model_m(demo_chart):  # type: ignore[no-untyped-def]
    from usvmission.grid.model import build_model
    from usvmission.units import parse_hex_side
    from usvmission.vessel import VesselProfile

    return build_model(demo_chart, VesselProfile(), parse_hex_side("100 m"))
