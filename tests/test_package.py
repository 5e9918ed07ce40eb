"""Package shape: the layout, public exports, py.typed, one edge module per heavy dependency, no import cycles."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import usvmission
from tests.conftest import ROOT

PKG = Path(usvmission.__file__).parent
EDGES = {
    "pyogrio": {"charts/reader.py"},
    "osgeo": set(),
    "pymavlink": {"vehicle/link.py", "vehicle/router.py", "sim/vehicle.py", "sim/relay.py"},
    "mavsdk": {"vehicle/mavsdk_backend.py"},
    "matplotlib": {"output/plot.py"},
    "gpxpy": {"mission/formats/gpx.py"},
    "lxml": {"mission/formats/rtz.py"},
    "pyais": {"traffic/aivdm.py"},
    "serial": {"traffic/feed.py"},
    "utide": {"tide/harmonic.py"},
    "ortools": {"tour/vrp.py"},
    "xarray": {"tide/netcdf.py"},
    "argparse": {f"cli/{p.name}" for p in (PKG / "cli").glob("*.py")},
}
SUBPACKAGES = {"charts", "grid", "routing", "tour", "mission", "mission/formats", "vehicle", "sim", "output", "cli", "tide",
               "traffic"}
TOP_LEVEL = {"__init__.py", "__main__.py", "errors.py", "units.py", "geo.py", "vessel.py", "atomic.py", "spec.py", "planner.py",
             "cache.py", "once.py", "kernels.py", "fleet.py"}


def modules() -> dict[str, Path]:
    """Dotted name -> file of every module of the package."""
    out = {}
    for path in PKG.rglob("*.py"):
        parts = list(path.relative_to(PKG.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imported(path: Path, known: set[str]) -> set[tuple[str, str]]:
    """(module, name) pairs a file imports from usvmission, anywhere in it (functions too)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update((a.name, "") for a in node.names if a.name.split(".")[0] == "usvmission")
        elif isinstance(node, ast.ImportFrom):
            assert node.level == 0, f"{path}: relative import (use absolute usvmission.* imports)"
            if node.module and node.module.split(".")[0] == "usvmission":
                for a in node.names:
                    sub = f"{node.module}.{a.name}"
                    out.add((sub, "") if sub in known else (node.module, a.name))
    return out


def third_party(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module.split(".")[0])
    return out


def import_graph() -> dict[str, set[str]]:
    mods = modules()
    return {name: {m for m, _ in imported(path, set(mods))} - {name} for name, path in mods.items()}


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle in a directed graph, as the list of its nodes, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (found := visit(m)):
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_find_cycle_finds_one() -> None:
    """The checker itself: a planted cycle is found, a DAG passes."""
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None


def test_no_import_cycle() -> None:
    """No cycle among usvmission modules, counting imports inside functions too."""
    cycle = find_cycle(import_graph())
    assert cycle is None, " -> ".join(cycle or [])


def test_no_private_names_across_modules() -> None:
    """No module imports another module's private (underscored) name."""
    mods = modules()
    bad = [f"{name} imports {src}.{what}" for name, path in mods.items()
           for src, what in imported(path, set(mods)) if what.startswith("_") and what != "__version__"]
    assert not bad, bad


@pytest.mark.parametrize("dep, allowed", sorted(EDGES.items()))
def test_heavy_dependency_lives_in_one_edge_module(dep: str, allowed: set[str]) -> None:
    """The planning core never imports GDAL, pymavlink, MAVSDK, matplotlib or the CLI library."""
    users = {p.relative_to(PKG).as_posix() for p in PKG.rglob("*.py") if dep in third_party(p)}
    assert users <= allowed, f"{dep} imported by {sorted(users - allowed)}"


def test_cli_imported_only_by_cli() -> None:
    """Nothing outside usvmission.cli imports it: printing and exit codes stay at the edge."""
    graph = import_graph()
    users = {n for n, deps in graph.items() if not n.startswith(("usvmission.cli", "usvmission.__main__")) and any(d.startswith("usvmission.cli") for d in deps)}
    assert not users, users


def test_layout() -> None:
    """The pipeline subpackages exist with a docstring each; only shared modules are left at the top."""
    for sub in SUBPACKAGES:
        init = PKG / sub / "__init__.py"
        assert init.exists(), sub
        assert ast.get_docstring(ast.parse(init.read_text())), f"{sub}/__init__.py has no docstring"
    top = {p.name for p in PKG.glob("*.py")}
    assert top == TOP_LEVEL, top ^ TOP_LEVEL
    assert not (ROOT / "sitl" / "__init__.py").exists(), "sitl/ holds regression material, not code"


def test_exports_and_typing_marker() -> None:
    """__all__ names exist, py.typed ships, the version comes from the package metadata."""
    for name in usvmission.__all__:
        assert hasattr(usvmission, name), name
    assert (PKG / "py.typed").exists()
    from importlib.metadata import version

    assert usvmission.__version__ == version("usvmission")


def test_install_holds_only_usvmission() -> None:
    """What ``pip install .`` installs: the usvmission package and its subpackages, no generic ``sitl``."""
    import tomllib

    from setuptools import find_packages

    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["packages"]["find"]
    found = set(find_packages(str(ROOT), include=cfg["include"]))
    assert {p.split(".")[0] for p in found} == {"usvmission"}, found
    assert {f"usvmission.{s.replace('/', '.')}" for s in SUBPACKAGES} <= found
