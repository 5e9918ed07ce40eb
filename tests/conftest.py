"""Shared fixtures: the real charts in ../shared/charts, the demo chart, small in-code charts."""

from __future__ import annotations

import itertools
import os
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SHARED_CHARTS = ROOT.parent / "shared" / "charts"
DEMO_CHART = ROOT / "charts" / "demo"
SHARED_SITL = ROOT.parent / "shared" / "sitl" / "ardupilot-rover-4.6.2"
REAL_CELLS = ["US5AK3MM.000", "US5OH10M.000", "US4MD81M.000", "US5WA22M.000", "GB5X01SW.000"]
# the commands the tests run keep their cache beside the other test files, shared by the workers (which also
# exercises two processes sharing one folder), never in the user's own cache folder
os.environ.setdefault("USVMISSION_CACHE_DIR", os.path.join(tempfile.gettempdir(), f"usvmission-test-cache-{os.getuid()}"))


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


def ardurover() -> Path:
    """
    The real ArduPilot Rover SITL binary: ``$ARDUROVER``, else the one in ../shared/sitl (then named in
    ``$ARDUROVER`` for usvmission's launcher). Skips without one; CI (``USVMISSION_REQUIRE_SHARED``) fails instead.
    """
    named = os.environ.get("ARDUROVER")
    if named and Path(named).exists():
        return Path(named)
    shared = SHARED_SITL / "bin" / "ardurover"
    if shared.exists():
        os.environ["ARDUROVER"] = str(shared)
        return shared
    if os.environ.get("USVMISSION_REQUIRE_SHARED"):
        pytest.fail(f"{shared} is missing: CI runs the ArduPilot tests against ../shared/sitl beside the clone")
    pytest.skip(f"no ardurover: set ARDUROVER or put ArduPilot's SITL in {SHARED_SITL} (usvmission never downloads it)")


_INSTANCES = itertools.count()


def sitl_instance() -> int:
    """A SITL instance number (``-I``) no other test in this run uses: each pytest worker has its own 40."""
    worker = os.environ.get("PYTEST_XDIST_WORKER", "gw0")
    w = int(worker[2:]) if worker.startswith("gw") and worker[2:].isdigit() else 0
    return 1 + 40 * w + next(_INSTANCES) % 40
