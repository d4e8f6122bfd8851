"""quad: the command line of quad-cascade (``./quad --help``), one module per command.

Each command module has ``register(subparsers)``, which adds its parser with ``func`` set to
its ``run(args) -> exit code``; the text it prints is formatted beside it. The lab's own
commands are listed here; other packages add theirs through the ``quad_lab.commands`` entry
point group (name = module), so a ROS-free install of the lab has the ROS-free commands only.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from types import ModuleType

from quad_core.params import ParameterError, announced_entry_points
from quad_lab.cli import montecarlo, params, reproduce, scenarios, sim, sweep, tune
from quad_lab.cli.common import scenario_help
from quad_lab.errors import CommandError

LAB_COMMANDS = (sim, montecarlo, sweep, tune, reproduce, params, scenarios)
COMMAND_GROUP = 'quad_lab.commands'
# Where a command of another package shows in --help: after the lab command it follows.
HELP_ORDER = ('sim', 'montecarlo', 'sweep', 'tune', 'reproduce', 'fly', 'demo', 'params', 'describe', 'scenarios')


def plugin_commands() -> dict[str, ModuleType]:
    """The command modules other installed packages register, by command name."""
    found = {}
    for ep in announced_entry_points().select(group=COMMAND_GROUP):  # one read per process
        found[ep.name] = importlib.import_module(ep.value)
    return found


def commands() -> list[ModuleType]:
    """Every command module, lab and plugins, in --help order (unknown names last, sorted)."""
    named = {m.__name__.rsplit('.', 1)[1]: m for m in LAB_COMMANDS}
    for name, module in plugin_commands().items():
        if name in named:
            raise SystemExit(f'quad: command {name!r} of {module.__name__} would shadow {named[name].__name__}')
        named[name] = module
    rank = {n: i for i, n in enumerate(HELP_ORDER)}
    return [named[n] for n in sorted(named, key=lambda n: (rank.get(n, len(rank)), n))]


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog='quad',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description='quad-cascade: cascaded quadrotor control over ROS 2, periodic or event-triggered.',
        epilog=scenario_help(),
    )
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    for command in commands():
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
    except CommandError as e:  # one readable line for what could not run
        print(f'quad: {e}', file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print('quad: interrupted', file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (./quad ... --json | head): what it wanted it has; no traceback,
        # and no second one when the interpreter flushes stdout at exit.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
