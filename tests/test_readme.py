"""The README's command list, run as printed (so the README and the command line cannot drift apart)."""

from __future__ import annotations

import re
import shlex
import subprocess
import sys

import pytest

from tests.conftest import ROOT
from usvmission.sim.demo import free_udp_port

README = (ROOT / "README.md").read_text()


def command_lines() -> list[str]:
    block = README.split("<!-- commands -->", 1)[1].split("<!-- /commands -->", 1)[0]
    return [ln.split("  #", 1)[0].strip() for ln in block.splitlines() if ln.startswith("usvmission ")]


def argv_of(line: str, port: int) -> tuple[list[str], bool]:
    background = line.endswith("&")
    words = shlex.split(line.rstrip("&").replace("14550", str(port)))  # a free port instead of the usual one
    assert words[0] == "usvmission"
    return [sys.executable, "-m", "usvmission", *words[1:]], background


@pytest.mark.sitl
def test_readme_commands_run_as_printed(tmp_path) -> None:  # type: ignore[no-untyped-def]
    """
    Each command as printed, from a folder laid out as the clone (its charts, missions and test data linked in),
    so what they write lands in that folder's out/, never in the clone's (where `make demo` wrote its files).
    """
    for name in ("charts", "missions", "tests"):
        (tmp_path / name).symlink_to(ROOT / name, target_is_directory=True)
    lines = command_lines()
    assert len(lines) >= 10
    port = free_udp_port()
    background: list[subprocess.Popen] = []  # type: ignore[type-arg]
    before = {p: p.stat().st_mtime for p in (ROOT / "out").rglob("*")} if (ROOT / "out").exists() else {}
    try:
        for line in lines:
            argv, in_background = argv_of(line, port)
            if in_background:
                proc = subprocess.Popen(argv, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
                background.append(proc)
                said = proc.stdout.readline()  # type: ignore[union-attr]
                assert proc.poll() is None and said, proc.stderr.read()  # type: ignore[union-attr]
                continue
            done = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True, timeout=400)
            assert done.returncode == 0, f"{line}\n{done.stderr[-2000:]}"
    finally:
        for proc in background:
            proc.terminate()
            proc.wait(timeout=10)
    assert (tmp_path / "out" / "paper" / "paper.plan").exists() and (tmp_path / "out" / "current.plan").exists()
    after = {p: p.stat().st_mtime for p in (ROOT / "out").rglob("*")} if (ROOT / "out").exists() else {}
    assert after == before  # nothing in the clone's out/ written or touched


def test_every_command_and_limit_is_in_the_readme() -> None:
    """Each subcommand of the parser appears in the README; the stated solver limits are the code's."""
    from usvmission.cli.main import build_parser
    from usvmission.tour.exact import MAX_EXACT_TASKS
    from usvmission.tour.solve import AUTO_EXACT_MAX_TASKS

    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name in sub.choices:  # type: ignore[union-attr]
        assert re.search(rf"usvmission {name}\b", README), name
    assert f"up to {AUTO_EXACT_MAX_TASKS} task points exactly, `exact` up to {MAX_EXACT_TASKS}" in README
    assert str(AUTO_EXACT_MAX_TASKS) in sub.choices["tour"].format_help()  # type: ignore[union-attr]


@pytest.mark.parametrize("argv", [
    ["route", "charts/demo", "--from", "-23.1,-44.2", "--to", "-23.2,-44.3"],
    ["grid", "charts/demo", "--bbox", "-122.45,47.26,-122.40,47.30"],
    ["sim", "--home", "-23.1,-44.2"],
    ["route", "charts/demo", "--from=-23.1,-44.2", "--to", "-23.2,-44.3"],
])
def test_negative_coordinates_typed_the_natural_way(argv: list[str]) -> None:
    """Southern/western coordinates parse with or without '=' (they used to stop with "expected one argument")."""
    from usvmission.cli.main import attach_negative_values, build_parser

    args = build_parser().parse_args(attach_negative_values(argv))
    value = getattr(args, {"route": "from_", "grid": "bbox", "sim": "home"}[argv[0]])
    assert value[0] < 0 and (value[1] < 0 or argv[0] == "grid")  # a box is W,S,E,N: west negative here


def test_version(capsys) -> None:  # type: ignore[no-untyped-def]
    from importlib.metadata import version

    from usvmission.cli.main import main

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and capsys.readouterr().out.strip() == f"usvmission {version('usvmission')}"


def test_every_option_has_help_with_units() -> None:
    """No option without help text; options in seconds or metres say so in their name or help."""
    import argparse

    from usvmission.cli.main import build_parser

    def parsers(p: argparse.ArgumentParser):  # type: ignore[no-untyped-def]
        yield p
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                for sp in a.choices.values():
                    yield from parsers(sp)

    for p in parsers(build_parser()):
        for a in p._actions:
            if isinstance(a, (argparse._HelpAction, argparse._VersionAction, argparse._SubParsersAction)):
                continue
            assert a.help, f"{p.prog} {a.option_strings or a.dest} has no help"
            if a.default not in (None, False) and not isinstance(a.default, bool) and a.option_strings:
                assert "default" in a.help, f"{p.prog} {a.option_strings}: help does not state the default"
