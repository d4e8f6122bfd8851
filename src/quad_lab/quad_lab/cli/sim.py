"""``quad sim``: one headless lockstep flight, no ROS."""

from __future__ import annotations

import argparse
import json
from typing import Any

from quad_lab.cli.common import add_command, add_scenario_options, flight_text, scenario_from


def register(sub: Any) -> None:
    p = add_command(
        sub,
        'sim',
        'headless lockstep simulation (no ROS)',
        run,
        'Fly a scenario headless in lockstep (deterministic for a seed) and print its metrics.',
    )
    add_scenario_options(p)


def run(args: argparse.Namespace) -> int:
    from quad_lab.core.lockstep import simulate

    report = simulate(scenario_from(args), args.mode, duration_s=args.duration).report()
    print(json.dumps(report) if args.json else flight_text(report))
    return 0
