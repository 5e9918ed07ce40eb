"""
The ``usvmission`` command line: thin handlers over the library.

Every handler parses its arguments, calls the library and writes its outputs.
A :class:`~usvmission.errors.UsvMissionError` becomes one line on stderr and
exit status 1; usage errors exit with 2 (argparse).
"""

from __future__ import annotations

import argparse
import sys
import warnings
from collections.abc import Sequence

from usvmission.cli import chart as cli_chart
from usvmission.cli import demo as cli_demo
from usvmission.cli import plan as cli_plan
from usvmission.cli import vehicle as cli_vehicle
from usvmission.cli.common import Handler
from usvmission.errors import UsvMissionError


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of every subcommand."""
    parser = argparse.ArgumentParser(prog="usvmission", description=(__doc__ or "").splitlines()[1])
    sub = parser.add_subparsers(dest="command", required=True)
    cli_chart.add_commands(sub)
    cli_plan.add_commands(sub)
    cli_vehicle.add_commands(sub)
    cli_demo.add_commands(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``usvmission`` script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    handler: Handler = args.handler
    try:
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
