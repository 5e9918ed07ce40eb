"""The grid's size limit is memory: a 1e8-cell model is refused, with the memory it needs, under a cap."""

from __future__ import annotations

import json
import os
import re
import resource
import subprocess
import sys

import pytest

from tests.conftest import DEMO_CHART, ROOT, shared_cell
from usvmission.grid.memory import BYTES_PER_CELL, memory_allowance, parse_bytes


def _run(args: list[str], env: dict[str, str] | None = None, cap_bytes: int | None = None) -> subprocess.CompletedProcess[str]:
    def cap() -> None:
        if cap_bytes is not None:
            resource.setrlimit(resource.RLIMIT_AS, (cap_bytes, cap_bytes))

    return subprocess.run([sys.executable, "-m", "usvmission", *args], capture_output=True, text=True, cwd=ROOT,
                          preexec_fn=cap, env={**os.environ, **(env or {})}, timeout=300)


def test_1e8_cells_refused_under_an_address_space_cap_with_the_memory_needed() -> None:
    cell = shared_cell("US5WA22M.000")
    out = _run(["grid", str(cell), "--hex-side", "0.7 m", "--json"], cap_bytes=3 * 2**30)
    assert out.returncode == 1
    line = [ln for ln in out.stderr.splitlines() if ln.startswith("error:")]
    assert len(line) == 1 and "Traceback" not in out.stderr
    found = re.search(r"(1\.0\de\+08) cells need about (\d+\.\d) GiB .*ulimit -v (\d+)\) leaves (\d+\.\d) GiB", line[0])
    assert found, line[0]
    cells, need = float(found.group(1)), float(found.group(2))
    assert need == pytest.approx((cells * BYTES_PER_CELL + 400 * 2**20) / 2**30, abs=0.06)
    assert float(found.group(4)) < need


def test_environment_limit_refuses_and_names_itself() -> None:
    out = _run(["grid", str(DEMO_CHART), "--hex-side", "5 m"], env={"USVMISSION_MEMORY_LIMIT": "500M"})
    assert out.returncode == 1 and "USVMISSION_MEMORY_LIMIT=500M" in out.stderr and "GiB" in out.stderr
    ok = _run(["grid", str(DEMO_CHART), "--hex-side", "500 m", "--json"], env={"USVMISSION_MEMORY_LIMIT": "8G"})
    assert ok.returncode == 0, ok.stderr


def test_model_takes_at_most_16_bytes_a_cell() -> None:
    out = _run(["grid", str(DEMO_CHART), "--hex-side", "100 m", "--json"])
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert 2 <= data["model_bytes_per_cell"] <= 16


def test_allowance_and_byte_sizes() -> None:
    assert parse_bytes("3G") == 3 * 2**30 and parse_bytes("512m") == 512 * 2**20 and parse_bytes("100") == 100
    assert parse_bytes("lots") is None
    allowance, source = memory_allowance()
    assert allowance > 0 and source
