"""quad: the command line of quad-cascade (``./quad --help``), one module per command.

Each command module has ``register(subparsers)``, which adds its parser with ``func`` set to
its ``run(args) -> exit code``; the text it prints is formatted beside it.
"""

from __future__ import annotations

import argparse
import sys

from quad_core.params import ParameterError

from . import bag, demo, describe, fly, montecarlo, params, replay, reproduce, scenarios, sim, sweep, tune
from .common import scenario_help

COMMANDS = (sim, montecarlo, sweep, tune, reproduce, fly, demo, params, describe, scenarios, bag, replay)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='quad',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description='quad-cascade: cascaded quadrotor control over ROS 2, periodic or event-triggered.',
        epilog=scenario_help(),
    )
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, 'func', None):
        parser.print_help()
        return 0
    try:
        return args.func(args)
    except ParameterError as e:
        print(f'quad: {e}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print('quad: interrupted', file=sys.stderr)
        return 130
    except Exception as e:
        from ..chunk_backends import BackendError
        from ..graph import GraphError

        if isinstance(e, (GraphError, BackendError)):  # one readable line for what could not run
            print(f'quad: {e}', file=sys.stderr)
            return 1
        raise
