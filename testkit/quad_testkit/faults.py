"""Fault injection for the reliability campaign (docs/reliability.md): an input storm, an
external publisher that sends every kind of bad message on the cascade's input topics; a lossy
network between the cascade's processes."""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from quad_msgs_util import interfaces

TESTKIT_DIR = Path(__file__).resolve().parents[1]  # on the storm process's path: the testkit is not installed
FAR_S = 1000.0  # how far a stale or future stamp is from the receiver's clock


def _stamp(header: Any, t: float) -> None:
    interfaces.sec_to_stamp(t, header.stamp)


def bad_control(kind: str, now: float) -> Any:
    from geometry_msgs.msg import WrenchStamped

    m = WrenchStamped()
    m.header.frame_id = interfaces.BODY_FRAME
    _stamp(m.header, now)
    m.wrench.force.z = 15.0
    if kind == 'nan':
        m.wrench.force.z = math.nan
    elif kind == 'inf':
        m.wrench.torque.x = math.inf
    elif kind == 'huge':
        m.wrench.force.z = 1e9
    elif kind == 'frame':
        m.header.frame_id = 'map'
    elif kind in ('stale', 'future'):
        _stamp(m.header, now + (FAR_S if kind == 'future' else -FAR_S))
    return m


def bad_setpoint(kind: str, now: float) -> Any:
    import numpy as np

    m = interfaces.setpoint_to_msg(np.array([[0.3, -0.3, 1.0, 30.0]]), now)
    if kind == 'nan':
        m.position[0] = math.nan
    elif kind == 'inf':
        m.position[3] = math.inf
    elif kind == 'huge':
        m.position[3] = 1e9
    elif kind == 'frame':
        m.header.frame_id = 'map'
    elif kind == 'names':
        m.name = ['a', 'b', 'c', 'd']
    elif kind in ('stale', 'future'):
        _stamp(m.header, now + (FAR_S if kind == 'future' else -FAR_S))
    return m


def bad_odometry(kind: str, now: float) -> Any:
    from nav_msgs.msg import Odometry

    m = Odometry()
    m.header.frame_id, m.child_frame_id = interfaces.WORLD_FRAME, interfaces.BODY_FRAME
    _stamp(m.header, now)
    m.pose.pose.orientation.w = 1.0
    m.pose.pose.position.z = 5.0
    if kind == 'nan':
        m.pose.pose.position.x = math.nan
    elif kind == 'inf':
        m.twist.twist.linear.z = -math.inf
    elif kind == 'huge':
        m.pose.pose.position.z = 1e9
    elif kind == 'frame':
        m.header.frame_id = 'map'
    elif kind == 'quaternion':
        m.pose.pose.orientation.w = 0.0
    elif kind in ('stale', 'future'):
        _stamp(m.header, now + (FAR_S if kind == 'future' else -FAR_S))
    return m


def bad_reference(kind: str, now: float) -> Any:
    import numpy as np

    from quad_core.state import RefSample

    ref = RefSample(0.0, np.array([3.0, 3.0, 3.0]), np.zeros(3), np.zeros(3), 0.0)
    m = interfaces.reference_to_msg(ref, now)
    tr = m.points[0].transforms[0]
    if kind == 'nan':
        tr.translation.x = math.nan
    elif kind == 'inf':
        m.points[0].velocities[0].linear.y = math.inf
    elif kind == 'huge':
        tr.translation.z = 1e9
    elif kind == 'frame':
        m.header.frame_id = 'map'
    elif kind == 'empty':
        m.points = []
    elif kind == 'future':
        _stamp(m.header, now + FAR_S)
    return m


# topic -> (message factory, the kinds of bad message it sends in turn)
STORM_TOPICS: dict[str, tuple[Callable[[str, float], Any], tuple[str, ...]]] = {
    interfaces.CONTROL: (bad_control, ('nan', 'inf', 'huge', 'frame', 'stale', 'future')),
    interfaces.ATTITUDE_SETPOINT: (bad_setpoint, ('nan', 'inf', 'huge', 'frame', 'names', 'stale', 'future')),
    interfaces.ODOM: (bad_odometry, ('nan', 'inf', 'huge', 'frame', 'quaternion', 'stale', 'future')),
    interfaces.REFERENCE: (bad_reference, ('nan', 'inf', 'huge', 'frame', 'empty', 'future')),
}


READY = 'storm ready'


class InputStorm:
    """A separate process on the flight's domain (a rogue participant, with its own interpreter)
    publishing bad messages on every input topic at rate_hz each for duration_s of wall time;
    start(), then join() (or stop(), to end it early) for what it sent per topic. Stamps are read
    from its own clock: simulated when use_sim_time (it follows /clock). With on_signal the
    process comes up and waits: go() starts its window (a storm injected at an instant of a
    flight, its process start-up and discovery already behind it)."""

    def __init__(
        self,
        domain: int,
        rate_hz: float,
        duration_s: float,
        use_sim_time: bool,
        namespace: str = '',
        on_signal: bool = False,
    ) -> None:
        self.args = [f'--rate={rate_hz}', f'--seconds={duration_s}', f'--namespace={namespace}']
        self.args += ['--sim-time'] if use_sim_time else []
        self.args += ['--on-signal'] if on_signal else []
        self.domain = domain
        self.sent: dict[str, int] = {}
        self._proc: subprocess.Popen | None = None

    def start(self) -> InputStorm:
        from quad_runner.graph import graph_env

        cmd = [sys.executable, '-m', 'quad_testkit.faults', *self.args]
        env = graph_env(self.domain)
        env['PYTHONPATH'] = os.pathsep.join(filter(None, (str(TESTKIT_DIR), env.get('PYTHONPATH'))))
        self._proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, text=True)
        return self

    def wait_ready(self) -> InputStorm:
        """Block until the storm process has its publishers (however long its start-up takes)."""
        line = self._proc.stdout.readline()
        if line.strip() != READY:
            raise RuntimeError(f'the input storm did not come up: {line!r}, exit {self._proc.poll()}')
        return self

    def go(self) -> None:
        """Start the window of a storm started with on_signal."""
        self._proc.send_signal(signal.SIGUSR1)

    def stop(self, timeout: float = 30.0) -> dict[str, int]:
        """End the storm now (SIGTERM: it stops publishing and reports); what it sent."""
        if self._proc.poll() is None:
            self._proc.send_signal(signal.SIGTERM)
        return self.join(timeout)

    def join(self, timeout: float | None = None) -> dict[str, int]:
        out, _ = self._proc.communicate(timeout=timeout)
        if self._proc.returncode != 0:
            raise RuntimeError(f'the input storm exited with code {self._proc.returncode}')
        self.sent = json.loads(out.strip().splitlines()[-1])
        return self.sent


def storm(
    rate_hz: float, duration_s: float, use_sim_time: bool, namespace: str = '', on_signal: bool = False
) -> dict[str, int]:
    """Publish the storm from this process (ROS_DOMAIN_ID from the environment); sent per topic.
    Says READY once its publishers exist; with on_signal its window starts at SIGUSR1."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from rclpy.signals import SignalHandlerOptions

    stopped, go = threading.Event(), threading.Event()
    # rclpy's own handlers would shut the context down under a publish in flight (seen in CI:
    # 'publisher's context is invalid'); SIGTERM only ends the loop, which then reports.
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGTERM, lambda *_: (stopped.set(), go.set()))
    signal.signal(signal.SIGUSR1, lambda *_: go.set())
    node = rclpy.create_node(
        'input_storm',
        namespace=namespace or '',
        parameter_overrides=[Parameter('use_sim_time', Parameter.Type.BOOL, use_sim_time)],
    )
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        pubs = {
            topic: node.create_publisher(type(f(kinds[0], 0.0)), topic, 10)
            for topic, (f, kinds) in STORM_TOPICS.items()
        }
        print(READY, flush=True)
        if on_signal:
            while not go.wait(0.05):
                executor.spin_once(timeout_sec=0.0)  # discovery and /clock go on meanwhile
        return _publish_for(node, executor, pubs, rate_hz, duration_s, stopped)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


def _publish_for(
    node: Any, executor: Any, pubs: dict[str, Any], rate_hz: float, duration_s: float, stopped: threading.Event
) -> dict[str, int]:
    sent = dict.fromkeys(pubs, 0)
    t0 = time.monotonic()
    k = 0
    while time.monotonic() - t0 < duration_s and not stopped.is_set():
        executor.spin_once(timeout_sec=0.0)  # /clock, when simulated
        now = node.get_clock().now().nanoseconds * 1e-9
        for topic, (factory, kinds) in STORM_TOPICS.items():
            pubs[topic].publish(factory(kinds[k % len(kinds)], now))
            sent[topic] += 1
        k += 1
        delay = t0 + k / rate_hz - time.monotonic()
        if delay > 0:
            time.sleep(delay)
    return sent


def main() -> None:
    ap = argparse.ArgumentParser(description='An input storm: bad messages on every input topic (docs/reliability.md).')
    ap.add_argument('--rate', type=float, default=1000.0, help='messages per second on each topic')
    ap.add_argument('--seconds', type=float, default=5.0, help='how long (wall time)')
    ap.add_argument('--sim-time', action='store_true', help='stamp from /clock')
    ap.add_argument('--namespace', default='', help="the vehicle's namespace")
    ap.add_argument('--on-signal', action='store_true', help='start publishing at SIGUSR1, not at once')
    args = ap.parse_args()
    print(json.dumps(storm(args.rate, args.seconds, args.sim_time, args.namespace, args.on_signal)), flush=True)


if __name__ == '__main__':
    main()


class NetworkError(RuntimeError):
    """The lossy network could not be built (needs root, ip and nft)."""


class LossyNetwork:
    """One network namespace per process group, joined by veth pairs on a bridge, with nftables
    dropping loss_pct % of the UDP packets each namespace receives from the others (numgen
    random; ``tc netem`` is not in every kernel). Discovery by multicast on the bridge. A
    context manager: everything it built is removed on exit (docs/reliability.md, packet loss)."""

    SUBNET = '10.77.0'

    def __init__(self, names: Sequence[str], loss_pct: float) -> None:
        tag = f'{os.getpid() % 10000}'
        self.namespaces = {name: f'qc{tag}_{name}' for name in names}
        self.bridge = f'qcbr{tag}'
        self.loss_pct = loss_pct

    def __enter__(self) -> LossyNetwork:
        try:
            self._build()
        except BaseException:
            self.__exit__()
            raise
        return self

    def _build(self) -> None:
        _run('ip', 'link', 'add', self.bridge, 'type', 'bridge', 'mcast_snooping', '0')
        _run('ip', 'link', 'set', self.bridge, 'up')
        for k, ns in enumerate(self.namespaces.values(), start=1):
            outside, inside = f'{self.bridge}v{k}', f'{self.bridge}p{k}'
            _run('ip', 'netns', 'add', ns)
            _run('ip', 'link', 'add', outside, 'type', 'veth', 'peer', 'name', inside)
            _run('ip', 'link', 'set', inside, 'netns', ns)
            _run('ip', 'link', 'set', outside, 'master', self.bridge, 'up')
            inns = ('ip', 'netns', 'exec', ns)
            _run(*inns, 'ip', 'addr', 'add', f'{self.SUBNET}.{k}/24', 'dev', inside)
            _run(*inns, 'ip', 'link', 'set', inside, 'up')
            _run(*inns, 'ip', 'link', 'set', 'lo', 'up')
            _run(*inns, 'ip', 'route', 'add', '224.0.0.0/4', 'dev', inside)
            if self.loss_pct > 0:
                per_mille = int(round(10 * self.loss_pct))
                rules = (
                    'table inet quad_loss {\n chain input {\n  type filter hook input priority 0;\n'
                    f'  iifname != "lo" meta l4proto udp numgen random mod 1000 < {per_mille} counter drop\n }}\n}}\n'
                )
                subprocess.run([*inns, 'nft', '-f', '-'], input=rules, text=True, check=True, capture_output=True)

    def __exit__(self, *exc: Any) -> None:
        for ns in self.namespaces.values():
            subprocess.run(['ip', 'netns', 'del', ns], capture_output=True)
        subprocess.run(['ip', 'link', 'del', self.bridge], capture_output=True)

    def command(self, name: str, argv: Sequence[str]) -> list[str]:
        """argv run inside the namespace of name."""
        return ['ip', 'netns', 'exec', self.namespaces[name], *argv]

    def dropped_packets(self) -> dict[str, int]:
        """Per namespace: packets its loss rule dropped so far."""
        out = {}
        for name, ns in self.namespaces.items():
            listing = subprocess.run(
                ['ip', 'netns', 'exec', ns, 'nft', 'list', 'table', 'inet', 'quad_loss'], capture_output=True, text=True
            ).stdout
            m = re.search(r'counter packets (\d+)', listing)
            out[name] = int(m.group(1)) if m else 0
        return out


# Which namespace each process of a lossy flight runs in (the recorder beside the plant).
LOSSY_NAMESPACE_OF = {
    'recorder': 'plant',
    'plant': 'plant',
    'attitude_controller': 'attitude',
    'position_controller': 'position',
}


def _wait_for_text(path: Path, text: str, timeout_s: float) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors='replace'):
            return
        time.sleep(0.1)
    raise RuntimeError(f'{path.name} never said {text!r} within {timeout_s:g} s')


# A vehicle that starts more than LATE_START_S behind its reference is scored from CATCH_UP_S after
# its start, or from as long after it as it started late: the demo's PD cascade, started up to 6 s
# behind its reference, tracks within 0.016 m RMS so scored (docs/reliability.md, packet loss).
LATE_START_S = 0.5
CATCH_UP_S = 2.0


def fly_over_lossy_network(mode: str, loss_pct: float, reliability: str, seconds: float, workdir: Path) -> dict:
    """The demo for `seconds` after its first command, each node in its own namespace of a
    LossyNetwork losing loss_pct % of UDP packets, the plant's control subscription `reliability`
    (reliable or best_effort); recorded. What was sent, taken, how late, the failsafes, the
    tracking RMS from the bag (docs/reliability.md, packet loss). Raises NetworkError when the
    namespaces cannot be built."""
    from quad_bag import report
    from quad_bag.store import read_bag
    from quad_lab.core.scenarios import get_scenario
    from quad_runner.graph import Launch, domain_lease, graph_env, node_commands, read_node_stats, write_parameters

    workdir.mkdir(parents=True, exist_ok=True)
    s = get_scenario('demo')
    # No runner's monitor here: each loop's first sample waits for its next stage and the
    # recorder, so the plant hears the flight from its first command.
    extra = {
        'attitude_controller': {'wait_readers': 2},
        'position_controller': {'wait_readers': 2},
    }
    if reliability != 'reliable':
        extra['plant'] = {'control_reliability': reliability}
    params = write_parameters(s, mode, workdir, '', None, extra, False, True, seconds)
    commands = dict(node_commands(params, workdir, '', False, workdir / 'bag'))
    with domain_lease() as dom, LossyNetwork(('plant', 'position', 'attitude'), loss_pct) as net:
        env = {**graph_env(dom), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET', 'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
        launch = Launch(env, workdir, 60.0)
        try:
            for name in ('recorder', 'plant', 'attitude_controller', 'position_controller'):
                launch.spawn(name, net.command(LOSSY_NAMESPACE_OF[name], commands[name]))
                time.sleep(1.0)
            # Not 'first control command' alone: the plant's start line ('holding until the first
            # control command') has it too, and the flights were cut short by the wait before.
            _wait_for_text(workdir / 'plant.log', 'first control command: integrating', 60.0)
            time.sleep(seconds)
            dropped = net.dropped_packets()
            launch.stop_in_order(recording=True)
        finally:
            launch.stop_all()
    stats = read_node_stats(workdir)
    att, pos, plant = (stats[k] or {} for k in ('attitude_controller', 'position_controller', 'plant'))
    # Scored from the plant's first integrated command: over a lossy link the plant's command
    # reader can match the attitude loop's writer seconds after the position loop heard the first
    # command and started its reference (reader-side discovery repairs at the heartbeat period), so
    # the vehicle starts late; that start is reported (start_lag_s), not scored as tracking.
    started, ref_started = plant.get('started_at_s'), pos.get('reference_started_at_s')
    lag = started - ref_started if started is not None and ref_started is not None else None
    scored_from = started
    if lag is not None and lag > LATE_START_S:
        # The reference has moved on by `lag` seconds: the catch-up is the late start, not tracking.
        scored_from = started + max(CATCH_UP_S, lag)
    rms = report.flight(read_bag(workdir / 'bag'), start_s=scored_from)['tracking'].get('rms_m')
    return {
        'mode': mode,
        'loss_pct': loss_pct,
        'control_reliability': reliability,
        'packets_dropped': dropped,
        'commands_sent': att.get('sent'),
        'commands_taken': plant.get('control_received'),
        'commands_lost': (att.get('sent') or 0) - (plant.get('control_received') or 0),
        'latency_p50_ms': 1e3 * (plant.get('latency_p50_s') or 0.0),
        'latency_p99_ms': 1e3 * (plant.get('latency_p99_s') or 0.0),
        'heartbeats': att.get('heartbeats'),
        'failsafe': {
            k: v
            for k, v in att.items()
            if k.startswith('failsafe_') and isinstance(v, int) and k != 'failsafe_sent' and v
        },
        'position_failsafe': {k: v for k, v in (pos.get('failsafe') or {}).items() if v},
        'motors_off': plant.get('motors_off'),
        'crashed': plant.get('crashed'),
        'attitude_missed_share': (att.get('loop') or {}).get('missed_share'),
        'rms_m': rms,
        'start_lag_s': lag,
        'scored_from_s': None if scored_from is None or started is None else scored_from - started,
        'exit_codes': launch.codes,
    }


def _run(*argv: str) -> None:
    out = subprocess.run(list(argv), capture_output=True, text=True)
    if out.returncode != 0:
        raise NetworkError(f'{" ".join(argv)}: {out.stderr.strip() or "failed"} (needs root, ip and nft)')
