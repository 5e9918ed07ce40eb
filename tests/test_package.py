"""Package shape: public exports, py.typed, and each heavy dependency imported by one edge module only."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import usvmission

PKG = Path(usvmission.__file__).parent
EDGES = {
    "pyogrio": {"chart.py"},
    "pymavlink": {"mavlink_link.py"},
    "mavsdk": {"mavsdk_backend.py"},
    "matplotlib": {"plot.py"},
    "argparse": {"cli.py", "cli_plan.py", "cli_vehicle.py"},
}


def imports_of(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module.split(".")[0])
    return out


@pytest.mark.parametrize("dep, allowed", sorted(EDGES.items()))
def test_heavy_dependency_lives_in_one_edge_module(dep: str, allowed: set[str]) -> None:
    """The planning core never imports GDAL, pymavlink, MAVSDK, matplotlib or the CLI library."""
    users = {p.name for p in PKG.glob("*.py") if dep in imports_of(p)}
    assert users <= allowed, f"{dep} imported by {sorted(users - allowed)}"


def test_exports_and_typing_marker() -> None:
    """__all__ names exist and py.typed ships."""
    for name in usvmission.__all__:
        assert hasattr(usvmission, name), name
    assert (PKG / "py.typed").exists()
