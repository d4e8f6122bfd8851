"""``quad describe``: Markdown tables of every parameter (docs/parameters.md is this output)."""

from __future__ import annotations

import argparse
from typing import Any

from quad_lab.cli.common import add_command


def register(sub: Any) -> None:
    add_command(
        sub,
        'describe',
        'print every node, controller, trigger and reference parameter',
        run,
        "Print Markdown tables of the parameters: each node's own (read from the node) and every "
        'controller, trigger and reference schema.',
    )


def run(args: argparse.Namespace) -> int:
    from quad_runner.describe import markdown

    print(markdown())
    return 0
