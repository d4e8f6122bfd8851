"""``quad params``: a scenario as a ROS 2 parameter file (for ros2 run and ros2 launch)."""

from __future__ import annotations

import argparse
from typing import Any

from quad_lab.cli.common import add_command, add_scenario_options, scenario_from


def register(sub: Any) -> None:
    p = add_command(
        sub,
        'params',
        'print a scenario as a ROS 2 parameter file',
        run,
        'Print the --params-file that gives plant, position_controller and attitude_controller '
        'the scenario (for ros2 run / ros2 launch on a normal ROS 2 install).',
    )
    add_scenario_options(p)
    p.add_argument('--namespace', default='', metavar='NS', help='node names under this namespace')


def run(args: argparse.Namespace) -> int:
    import yaml

    from quad_lab.node_params import as_params_file, node_parameters

    params = as_params_file(node_parameters(scenario_from(args), args.mode), args.namespace)
    print(yaml.safe_dump(params, sort_keys=False), end='')
    return 0
