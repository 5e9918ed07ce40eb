"""Fixtures of the mission tests: the paper's plan, planned once."""

from __future__ import annotations

import pytest

from tests.conftest import ROOT


@pytest.fixture(scope="session")
def paper_result():  # type: ignore[no-untyped-def]
    from usvmission.planner import plan
    from usvmission.spec import load_spec

    return plan(load_spec(ROOT / "missions" / "paper.toml"))
