"""Load and run the launch files of quad_bringup with the real launch API, as ``ros2 launch`` does.

launch is not on PyPI, so the test suite checks the launch files by parsing them
(tests/test_launch_config.py); this runs them, where launch can be put on the path:

    pip install --target DEPS --no-deps osrf-pycommon <launch>/launch <launch>/launch_xml \
        <launch_ros>/launch_ros          # Jazzy branches of ros2/launch and ros2/launch_ros
    PYTHONPATH=DEPS:$PYTHONPATH AMENT_PREFIX_PATH=DEPS:$AMENT_PREFIX_PATH ./quad python tools/check_launch_files.py

(launch_ros imports composition_interfaces, which is not on PyPI either: a module with
LoadNode, UnloadNode and ListNodes classes, each holding empty Request and Response classes, on
the path stands in for it; nothing here composes.)
Each case launches for a few seconds on its own ROS domain and reports which processes started,
how they exited, and for a recording how many control messages the bag holds. Exit 1 if a case
does not do what it should.
"""

from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import yaml
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription, LaunchService
from launch.actions import IncludeLaunchDescription, RegisterEventHandler, Shutdown, TimerAction
from launch.event_handlers import OnProcessExit, OnProcessStart
from launch.launch_description_sources import AnyLaunchDescriptionSource

from quad_runner.graph import domain_lease, graph_env

LOOPS = ['attitude_controller', 'plant', 'position_controller']


def launch(file: Path, args: dict[str, str], seconds: float) -> tuple[int, list[str], dict[str, int]]:
    started: list[str] = []
    exited: dict[str, int] = {}
    ld = LaunchDescription(
        [
            RegisterEventHandler(OnProcessStart(on_start=lambda ev, ctx: started.append(ev.action.name))),
            RegisterEventHandler(
                OnProcessExit(on_exit=lambda ev, ctx: exited.__setitem__(ev.action.name, ev.returncode))
            ),
            IncludeLaunchDescription(AnyLaunchDescriptionSource(str(file)), launch_arguments=list(args.items())),
            TimerAction(period=seconds, actions=[Shutdown(reason='check done')]),
        ]
    )
    with domain_lease() as dom:
        os.environ.update({k: v for k, v in graph_env(dom).items() if k.startswith('ROS_')})
        service = LaunchService(argv=[])
        service.include_launch_description(ld)
        code = service.run()
    return code, started, exited


def control_messages(bag: Path) -> int:
    from quad_bag import report
    from quad_bag.store import read_bag

    b = read_bag(bag)
    topic = report.find_topic(b, 'control')
    return b.topics[topic].count if topic else 0


def main() -> int:
    share = Path(get_package_share_directory('quad_bringup')) / 'launch'
    scratch = Path(tempfile.mkdtemp(prefix='quad-launch-check-'))
    slow = scratch / 'slow.yaml'
    slow.write_text(yaml.safe_dump({'/**/attitude_controller': {'ros__parameters': {'relative.max_silence_s': 1.5}}}))
    cases = [
        ('python, demo periodic', share / 'cascade.launch.py', {}, LOOPS),
        ('python, paper003 on sync', share / 'cascade.launch.py', {'scenario': 'paper003', 'sync': 'true'}, LOOPS),
        (
            'xml, event, recording',
            share / 'cascade.launch.xml',
            {'mode': 'event', 'record': 'true', 'bag': str(scratch / 'bag'), 'namespace': 'uav1'},
            sorted([*LOOPS, 'recorder']),
        ),
        (
            'python, three vehicles, recording',
            share / 'cascade.launch.py',
            {'mode': 'event', 'vehicles': '3', 'record': 'true', 'bag': str(scratch / 'fleet')},
            sorted([*LOOPS * 3, 'recorder']),
        ),
        (
            'python, the stack example (managed cascade, stand-in manager and planner)',
            share / 'stack_example.launch.py',
            {},
            sorted([*LOOPS, 'example_planner', 'lifecycle_manager']),
        ),
        (
            'xml, heartbeat the plant would not wait for',
            share / 'cascade.launch.xml',
            {'mode': 'event', 'params_file': str(slow)},
            [],
        ),
    ]
    ok = True
    for title, file, args, expected in cases:
        code, started, exited = launch(file, args, 8.0)
        names = sorted(n.rsplit('-', 1)[0] for n in started)
        good = names == expected and all(c == 0 for c in exited.values()) and (code == 0) == bool(expected)
        line = f'{title}: launch exit {code}, started {names or "nothing"}, exits {exited}'
        if 'record' in args:
            try:
                n = control_messages(Path(args['bag']))
            except (OSError, ValueError) as e:  # BagError is a ValueError: no bag was written
                n, line = 0, f'{line}, no bag ({e})'
            good &= n > 0
            line += f', bag holds {n} control messages'
        print(('ok   ' if good else 'FAIL ') + line)
        ok &= good
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
