"""Shared fixtures. Tests run through ``./quad test`` (make test), so the installed packages
(install/, what ``ros2 run`` uses) are the ones under test."""

from __future__ import annotations

import contextlib
import itertools
import os
import subprocess
import sys
from pathlib import Path

import pytest

# QUAD_ROOT (set by ./quad) wins, so a staged copy of the tests (tools/mutation.py) reads the repository.
ROOT = Path(os.environ.get('QUAD_ROOT') or Path(__file__).resolve().parents[1])


@pytest.fixture(scope='session')
def root() -> Path:
    return ROOT


def run_quad(*args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    env = dict(os.environ, QUAD_SKIP_SETUP='1')
    return subprocess.run([str(ROOT / 'quad'), *args], capture_output=True, text=True, timeout=timeout, env=env)


# CI sets it (.ci/run): there a test that lacks what it needs from the machine fails, never skips.
REQUIRE_SYSTEM = 'QUAD_TEST_REQUIRE_SYSTEM'


def needs_from_the_machine(what: str) -> None:
    """Skip the calling test with one line naming what the machine lacks (root, nft), or fail
    with that line where QUAD_TEST_REQUIRE_SYSTEM=1, as CI sets it."""
    test = os.environ.get('PYTEST_CURRENT_TEST', '').split(' ')[0]  # pytest names the helper's line
    if os.environ.get(REQUIRE_SYSTEM) == '1':
        pytest.fail(f'{test} needs {what} ({REQUIRE_SYSTEM}=1 turns this skip into a failure)')
    pytest.skip(f'{test} needs {what}')


def kill_node(name: str):
    """A fly() action: SIGKILL the flight's process name; returns when (the flight's clock)."""

    def action(view):
        view.launch.kill(name)
        return view.now()

    return action


def restart_node(name: str, extra_args=None):
    """A fly() action: start the killed process name again, with extra_args(view) appended
    (its arguments as they are at the restart) when given; returns when."""

    def action(view):
        view.launch.restart(name, extra_args(view) if extra_args else [])
        return view.now()

    return action


def flew_to_the_end(plant: dict, state: str = 'flying') -> bool:
    """The plant's stats at exit say it was in state until the attitude loop stopped: the loop
    stops first, so on a loaded machine the plant may outlive its last command by the motor
    watchdog's timeout and hand the vehicle to its fallback once, after the flight (by default it
    then levels and descends, or has landed; with motors_off it falls, and if it outlives the fall
    too, crashes after its last command) (docs/failsafes.md)."""
    if plant['motors_off'] > 1 or (plant.get('crashed') and not fell_after_the_flight(plant)):
        return False
    if state == 'landed':
        return plant['state'] == 'landed'
    after_the_flight = ('levelling', 1), ('landed', 1), ('motors_off', 1), ('crashed', 1)
    return (plant['state'], plant['motors_off']) in (('flying', 0), *after_the_flight)


def fell_after_the_flight(plant: dict) -> bool:
    """The plant crashed once its commands had stopped: motors off once, the crash after the last
    command it took."""
    crash, last = plant.get('crashed'), plant.get('last_command_t_s')
    return bool(crash) and plant['motors_off'] == 1 and last is not None and crash['t_s'] > last


sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(ROOT / 'testkit'))  # the fault injectors and soak drivers (not installed)


def command_stamps(messages: list) -> list[float]:
    """The header stamps (s) of recorded stamped messages (bag.store.BagMessage), in log order."""
    from quad_msgs_util.odometry_cdr import read_header

    return [read_header(m.data)[0] for m in messages]


def longest_stamp_gap(messages: list) -> float:
    """The longest time between consecutive stamps: a message lost, where log times show only delay."""
    return max(b - a for a, b in itertools.pairwise(command_stamps(messages)))


@contextlib.contextmanager
def private_ros_context():
    """An rclpy context on a domain of its own (leased, so no other graph hears it), shut down
    at the end: for tests that build nodes in-process."""
    import rclpy

    from quad_runner.graph import domain_lease

    with domain_lease() as dom:
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=dom)
        try:
            yield ctx
        finally:
            rclpy.try_shutdown(context=ctx)
