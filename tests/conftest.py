"""Shared fixtures: the real charts in ../shared/charts, the demo chart, small in-code charts."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest
from hypothesis import settings

# no deadline on any property test: a timing is not a property (one example took 313 ms against hypothesis's default
# 200 ms under a second test run's load, and the test failed as "flaky"); timings are bench/'s
settings.register_profile("usvmission", deadline=None)
settings.load_profile("usvmission")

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


#: Where each SITL instance number is taken (a lock file each), for every test run on this machine.
SITL_LOCKS = Path(tempfile.gettempdir()) / f"usvmission-sitl-{os.getuid()}"
_TAKEN: list[int] = []  # the open lock files of the instances this process took: held until it ends


def sitl_instance() -> int:
    """
    A SITL instance number (``-I``) no other test uses, in this run or in another run beside it (two `make test` at
    once had each worker gwN take the same numbers): each number is taken with an exclusive lock on its file in
    :data:`SITL_LOCKS`, held until this process ends, and only while its TCP port 5760+10*I is free.
    """
    import fcntl
    import socket

    SITL_LOCKS.mkdir(exist_ok=True)
    for instance in range(1, 250):
        fd = os.open(SITL_LOCKS / f"{instance}.lock", os.O_CREAT | os.O_RDWR, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
                s.bind(("127.0.0.1", 5760 + 10 * instance))
        except OSError:
            os.close(fd)
            continue
        _TAKEN.append(fd)
        return instance
    raise RuntimeError(f"every SITL instance number 1-249 is taken (locks in {SITL_LOCKS})")


#: Real-SITL tests run in this many xdist groups (``--dist loadgroup``, as `make test` runs): never more of them at
#: once, however many workers, as each SITL and the commands around it keep a core busy (with four workers and no
#: groups three of them failed under that load in one rehearsal of three).
SITL_GROUPS = 2


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """
    The real-SITL tests first (they are the longest, and a long test begun last keeps one worker busy after the
    others are done), each in one of :data:`SITL_GROUPS` groups taken in turn; every other test keeps its place.
    """
    real = [it for it in items if it.get_closest_marker("ardupilot") is not None]
    for k, item in enumerate(real):
        item.add_marker(pytest.mark.xdist_group(f"ardupilot-{k % SITL_GROUPS}"))
    rest = [it for it in items if it.get_closest_marker("ardupilot") is None]
    items[:] = real + rest
