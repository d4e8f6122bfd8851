"""``quad scenarios``: the named scenarios."""

from __future__ import annotations

import argparse
from typing import Any

from quad_lab.cli.common import add_command, scenario_help


def register(sub: Any) -> None:
    add_command(sub, 'scenarios', 'list the scenarios', run, 'List the named scenarios.', scenarios_epilog=False)


def run(args: argparse.Namespace) -> int:
    print(scenario_help())
    return 0
