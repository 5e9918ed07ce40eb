"""Command-line handlers for planning: route, tour, plan, export."""

from __future__ import annotations

import argparse
from typing import Any


def add_commands(sub: Any) -> None:
    """Register the planning subcommands."""
    del sub
