"""
The ``usvmission`` command line: the parser, the entry point and how errors become exit codes.

A :class:`~usvmission.errors.UsvMissionError` becomes one line ``error: Kind: cause`` on stderr and exit
status 1 (``check`` uses 4 for a route with alarms); usage errors exit with 2 (argparse).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence

from usvmission.cli import amend as cli_amend
from usvmission.cli import bridge as cli_bridge
from usvmission.cli import chart as cli_chart
from usvmission.cli import check as cli_check
from usvmission.cli import demo as cli_demo
from usvmission.cli import plan as cli_plan
from usvmission.cli import resume as cli_resume
from usvmission.cli import survey as cli_survey
from usvmission.cli import vehicle as cli_vehicle
from usvmission.cli.common import Handler
from usvmission.errors import UsvMissionError

DESCRIPTION = "Safe paths for unmanned surface vessels from S-57 charts, as MAVLink missions an autopilot flies."
EXAMPLES = """examples:
  usvmission demo missions/paper.toml --speedup 2000      plan the paper's scenario, write its files, fly it (simulated)
  usvmission route charts/demo --from 21.83,112.663 --to 21.664787,112.753098 -o route
  usvmission upload --connect udpout:127.0.0.1:14550 missions/paper/paper.plan --set-params

Not for navigation. Run `usvmission COMMAND --help` for a command's options."""
#: Options that take a coordinate or a box: "-23.1,-44.2" after them is their value, not an option.
COORDINATE_OPTIONS = ("--from", "--to", "--home", "--bbox")


def attach_negative_values(argv: list[str]) -> list[str]:
    """``--from -23.1,-44.2`` -> ``--from=-23.1,-44.2`` (argparse takes a leading '-' for an option)."""
    out: list[str] = []
    k = 0
    while k < len(argv):
        if argv[k] in COORDINATE_OPTIONS and k + 1 < len(argv) and argv[k + 1].startswith("-") and argv[k + 1][1:2].isdigit():
            out.append(f"{argv[k]}={argv[k + 1]}")
            k += 2
        else:
            out.append(argv[k])
            k += 1
    return out


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    from usvmission import __version__

    parser = argparse.ArgumentParser(prog="usvmission", description=DESCRIPTION, epilog=EXAMPLES,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"usvmission {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    cli_chart.add_commands(sub)
    cli_plan.add_commands(sub)
    cli_check.add_commands(sub)
    cli_vehicle.add_commands(sub)
    cli_bridge.add_commands(sub)
    cli_demo.add_commands(sub)
    cli_survey.add_commands(sub)
    cli_resume.add_commands(sub)
    cli_amend.add_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``usvmission`` script."""
    parser = build_parser()
    try:
        args = parser.parse_args(attach_negative_values(list(sys.argv[1:] if argv is None else argv)))
        handler: Handler = args.handler
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return handler(args)
    except UsvMissionError as exc:
        print(f"error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 1


if __name__ == "__main__":
    sys.exit(main())
