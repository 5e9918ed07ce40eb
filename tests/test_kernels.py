"""Preloading the planning kernels: the compilations a query uses, loaded before it, and never a new one."""

from __future__ import annotations

import json
import subprocess
import sys

from tests.conftest import DEMO_CHART, ROOT
from usvmission import kernels

#: In a fresh process: (optionally) preload, note each kernel's overloads, run one route query on the demo
#: chart, note them again.
SCRIPT = """
import json, sys
import numba
from usvmission import kernels
from usvmission.charts.reader import read_chart
from usvmission.grid.model import build_model
from usvmission.routing.route import plan_route
from usvmission.units import parse_hex_side
from usvmission.vessel import VesselProfile

kernels._started.update(kernels.QUERY_KERNELS)  # build_model's own preload is off: this script does it or not
if sys.argv[2] == "preload":
    kernels._started.clear()
    kernels.preload(kernels.QUERY_KERNELS, background=False)

def counts():
    import importlib
    out = {}
    for name in kernels.QUERY_KERNELS:
        mod, _, attr = name.partition(":")
        out[name] = len(getattr(importlib.import_module(mod), attr).overloads)
    return out

before = counts()
model = build_model(read_chart(sys.argv[1]), VesselProfile(), parse_hex_side("0.002 deg"))
plan_route(model, (21.83, 112.663), (21.664787, 112.753098))
print(json.dumps({"before": before, "after": counts()}))
"""


def _run(mode: str) -> dict[str, dict[str, int]]:
    out = subprocess.run([sys.executable, "-c", SCRIPT, str(DEMO_CHART), mode], capture_output=True, text=True,
                         cwd=ROOT, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])  # type: ignore[no-any-return]


def test_a_preload_loads_what_the_query_then_uses_and_nothing_more() -> None:
    plain = _run("none")  # also fills numba's cache where it was empty
    used = {k for k, n in plain["after"].items() if n}
    assert {"usvmission.routing.search:search_kernel", "usvmission.routing.smooth:smooth_paper_kernel"} <= used
    assert not any(plain["before"].values())
    pre = _run("preload")
    for name in used:
        assert pre["before"][name] >= 1, f"{name} was not preloaded"
        assert pre["after"][name] == pre["before"][name], f"the query compiled {name} for another signature"


def test_each_kernel_is_preloaded_once_a_process() -> None:
    name = ("tests.test_kernels:nothing_here",)
    first = kernels.preload(name, background=False)
    assert first is None
    assert name[0] in kernels._started
    assert kernels.preload(name) is None  # started already: no second thread


def test_a_kernel_without_a_cache_has_no_cached_signatures() -> None:
    import numba

    @numba.njit
    def add(a: int, b: int) -> int:
        return a + b

    add(1, 2)
    assert kernels.cached_signatures(add) == []
