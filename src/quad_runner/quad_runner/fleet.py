"""Several vehicles in one graph (``./quad fly --vehicles N``): N namespaced cascades, /uav1 to
/uavN, on one ROS domain and the wall clock, vehicle k started and flying its reference
``spacing_m`` x (k - 1) along x from the first, and one recorder for all of them.

Each vehicle is the same three executables with their own parameter file; what each did comes
from its nodes' counters at exit and, with a recording, from the bag per vehicle
(``./quad bag traffic --vehicle /uav2``)."""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from quad_cascade.nodes import CASCADE, RECORDER
from quad_lab.core.scenarios import Scenario
from quad_lab.node_params import as_params_file
from quad_runner.graph import (
    RECORDED,
    GraphClient,
    GraphError,
    Launch,
    domain_lease,
    executable,
    graph_env,
    read_node_stats,
    stop,
    stop_commanding,
    wait_exit,
    write_parameters,
)

DEFAULT_SPACING_M = 2.0


@dataclass
class FleetFlight:
    namespaces: list[str]
    exit_codes: dict[str, int]
    node_stats: dict[str, dict[str, Any]]  # namespace -> read_node_stats
    workdir: Path
    bag: Path | None


def vehicle_offsets(n: int, spacing_m: float) -> list[tuple[float, float, float]]:
    return [(spacing_m * k, 0.0, 0.0) for k in range(n)]


def _vehicle_commands(s: Scenario, mode: str, workdir: Path, k: int, offset: tuple, recording: bool) -> list:
    ns = f'/uav{k}'
    start = tuple(a + b for a, b in zip(s.initial_position, offset))
    # Each output waits for its next loop and the recorder. control has one more reader, the
    # runner's probe: without counting it, it could let a loop start before the recorder
    # listened (seen: a bag 2 short).
    readers = 1 + int(recording)
    extra = {
        'position_controller': {'reference_offset': list(offset), 'wait_readers': readers},
        'attitude_controller': {'wait_readers': readers + 1},
    }
    sub = workdir / ns.strip('/')
    sub.mkdir(parents=True, exist_ok=True)
    params = write_parameters(s.with_changes(initial_position=start), mode, sub, ns, None, extra)
    return [
        (
            f'{ns}/{spec.name}',
            [
                executable(spec.package, spec.executable),
                '--ros-args',
                '--params-file',
                str(params),
                '-r',
                f'__ns:={ns}',
            ],
        )
        for spec in CASCADE
    ]


def _recorder_command(workdir: Path, namespaces: list[str], bag: Path) -> tuple[str, list[str]]:
    topics, types = [], []
    for topic, type_name in RECORDED:
        names = [topic] if topic.startswith('/') else [f'{ns}/{topic}' for ns in namespaces]
        topics += names
        types += [type_name] * len(names)
    params = {'output': str(bag.resolve()), 'topics': topics, 'types': types}
    path = workdir / 'recorder.yaml'
    path.write_text(yaml.safe_dump(as_params_file({'recorder': params}), sort_keys=False))
    return 'recorder', [executable(RECORDER.package, RECORDER.executable), '--ros-args', '--params-file', str(path)]


def fly_fleet(
    s: Scenario,
    mode: str,
    duration_s: float,
    vehicles: int,
    workdir: Path | None = None,
    record: str | Path | None = None,
    spacing_m: float = DEFAULT_SPACING_M,
    connect_timeout_s: float = 90.0,
) -> FleetFlight:
    """Fly vehicles cascades for duration_s of wall time after every one of them is flying."""
    if vehicles < 1:
        raise GraphError(f'--vehicles must be at least 1, got {vehicles}')
    workdir = Path(workdir or tempfile.mkdtemp(prefix='quad-fleet-'))
    workdir.mkdir(parents=True, exist_ok=True)
    namespaces = [f'/uav{k}' for k in range(1, vehicles + 1)]
    offsets = vehicle_offsets(vehicles, spacing_m)
    commands = [
        c for k, off in enumerate(offsets, 1) for c in _vehicle_commands(s, mode, workdir, k, off, record is not None)
    ]
    bag = Path(record) if record is not None else None
    with domain_lease() as dom:
        launch = Launch(graph_env(dom), workdir, connect_timeout_s)
        probe = GraphClient(dom)
        try:
            if bag is not None:
                name, cmd = _recorder_command(workdir, namespaces, bag)
                launch.spawn(name, cmd)
                launch.wait_for(lambda: _recorder_ready(probe, namespaces), 'recorder not subscribed')
            counts = probe.count_messages([f'{ns}/control' for ns in namespaces])
            for name, cmd in commands:
                launch.spawn(name, cmd, name.strip('/').replace('/', '.'))
            launch.wait_for(lambda: probe.spin_and(lambda: all(counts.values())), 'not every vehicle is flying')
            end = time.monotonic() + duration_s
            while time.monotonic() < end:
                probe.spin_and(lambda: False)
                launch.check_alive('during the flight')
            by_name = {p.name: p for p in launch.procs}
            # As Launch.stop_in_order: the attitude loops until their last commands, then position
            # loops and plants at once.
            loops = [by_name[f'{ns}/attitude_controller'] for ns in namespaces]
            stop_commanding([(p, workdir / ns.strip('/') / 'attitude_stats.json') for p, ns in zip(loops, namespaces)])
            rest = [by_name[f'{ns}/{n}'] for ns in namespaces for n in ('position_controller', 'plant')]
            codes = stop(rest, together=True)
            codes |= {p.name: wait_exit(p) for p in loops}
            if bag is not None:
                codes |= stop([by_name['recorder']])
        finally:
            stop(launch.procs)
            probe.close()
    stats = {ns: read_node_stats(workdir / ns.strip('/')) for ns in namespaces}
    return FleetFlight(namespaces, codes, stats, workdir, bag)


def _recorder_ready(probe: GraphClient, namespaces: list[str]) -> bool:
    node = probe.node
    return all(
        any(i.node_name == 'recorder' for i in node.get_subscriptions_info_by_topic(f'{ns}/control'))
        for ns in namespaces
    )
