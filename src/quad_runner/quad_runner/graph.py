"""Start a vehicle's ROS graph as separate processes, fly it, stop it, report from the topics.

The processes are the installed executables that ``ros2 run`` finds (``<prefix>/lib/<pkg>/<exe>``
of each package in the ament index), each started with ``--ros-args --params-file``. Each flight
gets its own ROS_DOMAIN_ID (a lock file per id keeps parallel flights apart) and localhost-only
discovery; every process is stopped by its own pid with SIGINT, and killed if it does not exit.
"""

from __future__ import annotations

import fcntl
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
import yaml
from ament_index_python.packages import PackageNotFoundError, get_package_prefix
from geometry_msgs.msg import WrenchStamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.signals import SignalHandlerOptions
from std_srvs.srv import Trigger

from quad_bag.flight_report import flight_report
from quad_cascade.launch_checks import dds_environment
from quad_cascade.nodes import CASCADE, RECORDER, VEHICLE
from quad_lab.core.lockstep import _steps
from quad_lab.core.scenarios import Scenario
from quad_lab.errors import CommandError
from quad_lab.node_params import as_params_file, check_watchdog, node_parameters, share_command_timeout
from quad_msgs_util import interfaces
from quad_node_framework.lifecycle import ANSWER_ATTEMPT_S, GOAL_OF
from quad_node_framework.node_support import make_executor
from quad_position_ctl.core.references import make_reference
from quad_runner.monitor import Monitor

VEHICLE_PROCESS = VEHICLE.name  # the process that hosts all three nodes with one_process
STALL_S = 60.0  # a sync flight whose clock does not move for this long has stopped
# What ./quad fly --record keeps: the vehicle's topics and the sender's transmission counters.
RECORDED = (
    (interfaces.ODOM, 'nav_msgs/msg/Odometry'),
    (interfaces.REFERENCE, 'trajectory_msgs/msg/MultiDOFJointTrajectory'),
    (interfaces.ATTITUDE_SETPOINT, 'sensor_msgs/msg/JointState'),
    (interfaces.CONTROL, 'geometry_msgs/msg/WrenchStamped'),
    ('attitude_controller/transmissions', 'diagnostic_msgs/msg/DiagnosticStatus'),
    ('/diagnostics', 'diagnostic_msgs/msg/DiagnosticArray'),
    ('position_controller/flown_path', 'nav_msgs/msg/Path'),
    ('position_controller/reference_path', 'nav_msgs/msg/Path'),
    ('position_controller/vehicle_marker', 'visualization_msgs/msg/Marker'),
)
DOMAIN_IDS = range(20, 230)  # valid ROS 2 domain ids on Linux, clear of the default 0
LOCK_DIR = Path(tempfile.gettempdir()) / 'quad-cascade-domains'


class GraphError(CommandError):
    """The graph could not be brought up or stopped as expected; one readable line."""


def executable(package: str, name: str) -> str:
    """The path ``ros2 run package name`` would execute."""
    try:
        prefix = get_package_prefix(package)
    except PackageNotFoundError:
        raise GraphError(f'package {package} is not installed (run make, or source install/setup.bash)') from None
    path = os.path.join(prefix, 'lib', package, name)
    if not os.access(path, os.X_OK):
        raise GraphError(f'{path} is missing or not executable')
    return path


@contextmanager
def domain_lease(preferred: int | None = None) -> Iterator[int]:
    """A ROS_DOMAIN_ID no other flight on this machine holds, for the duration of the block."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    candidates = [preferred] if preferred is not None else list(DOMAIN_IDS)
    if preferred is None:
        start = (os.getpid() * 7) % len(candidates)
        candidates = candidates[start:] + candidates[:start]
    for domain in candidates:
        fh = open(LOCK_DIR / f'{domain}.lock', 'w')  # noqa: SIM115 -- the lock is held across the yield
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            continue
        try:
            yield domain
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)
            fh.close()
        return
    raise GraphError('no free ROS_DOMAIN_ID (every one is held by another flight)')


def graph_env(domain: int) -> dict[str, str]:
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_LOCALHOST_ONLY', None)  # deprecated in Jazzy; the range above replaces it
    env.pop('ROS_STATIC_PEERS', None)
    env.update(dds_environment('udp', os.environ))
    env['PYTHONUNBUFFERED'] = '1'
    env['RCUTILS_COLORIZED_OUTPUT'] = '0'
    return env


@dataclass
class Proc:
    name: str
    popen: subprocess.Popen
    log_path: Path

    def log_tail(self, n: int = 6) -> str:
        try:
            lines = self.log_path.read_text(errors='replace').strip().splitlines()
        except OSError:
            return ''
        return '\n'.join(lines[-n:])


def cpu_seconds(pid: int) -> float | None:
    """User + system CPU time of a process so far (Linux /proc), None if it is gone."""
    try:
        fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


LOOP_STOP_WAIT_S = 3.0  # for the attitude loops' last commands before the plants are stopped
MTIME_SLACK_S = 0.05  # file times are coarser than time.time()


def stop(procs: list[Proc], timeout: float = 10.0, together: bool = False) -> dict[str, int]:
    """SIGINT each process by its pid (in the order given) and wait for it, SIGKILL what is left;
    together: SIGINT them all first, then wait for each."""
    codes: dict[str, int] = {}
    if together:
        for p in procs:
            if p.popen.poll() is None:
                p.popen.send_signal(signal.SIGINT)
    for p in procs:
        if p.popen.poll() is None and not together:
            p.popen.send_signal(signal.SIGINT)
        codes[p.name] = wait_exit(p, timeout)
    return codes


def stop_commanding(loops: list[tuple[Proc, Path]]) -> None:
    """SIGINT each attitude loop and wait until each has sent its last command: its stats file
    (the path beside it) is written (close(), before the middleware's teardown, which on a slow
    machine took long enough for the plant's watchdog and a fall from 1 m) or it exited; at most
    LOOP_STOP_WAIT_S. The plants are stopped next."""
    signalled = time.time()
    for p, _ in loops:
        if p.popen.poll() is None:
            p.popen.send_signal(signal.SIGINT)
    deadline = time.monotonic() + LOOP_STOP_WAIT_S
    waiting = list(loops)
    while waiting and time.monotonic() < deadline:
        waiting = [
            (p, stats) for p, stats in waiting if p.popen.poll() is None and not _written_since(stats, signalled)
        ]
        time.sleep(0.02)


def _written_since(path: Path, t: float) -> bool:
    try:
        return path.stat().st_mtime >= t - MTIME_SLACK_S
    except OSError:
        return False  # not written yet


def wait_exit(p: Proc, timeout: float = 10.0) -> int:
    """The exit code of a process already asked to stop; after timeout its stacks into its log
    (SIGUSR1, run_node), then SIGKILL."""
    try:
        return p.popen.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        p.popen.send_signal(signal.SIGUSR1)
        time.sleep(0.5)
        p.popen.kill()
        return p.popen.wait()


@dataclass
class Flight:
    report: dict[str, Any]
    exit_codes: dict[str, int]
    node_stats: dict[str, Any]
    workdir: Path
    actions: list[tuple[float, Any]] = field(default_factory=list)  # (flight time, what each returned)

    def failed_nodes(self, lines: int = 40) -> str:
        """Each process that exited non-zero, its code and the end of its log ('' if none did):
        what a test's assertion or make demo shows, since the workdir is gone after a CI run."""
        said = []
        for name, code in self.exit_codes.items():
            if code == 0:
                continue
            log = self.workdir / f'{name}.log'
            try:
                tail = '\n'.join(log.read_text(errors='replace').strip().splitlines()[-lines:])
            except OSError:
                tail = '(no log)'
            said.append(f'{name} exited with code {code}; end of {log}:\n{tail}')
        return '\n'.join(said)


class GraphClient:
    """What a user does to a running flight from outside: set parameters through the nodes'
    parameter services (as ``ros2 param set``), call services (as ``ros2 service call``) and
    publish messages (as ``ros2 topic pub``); its own rclpy context on the flight's domain."""

    def __init__(self, domain: int, namespace: str = '') -> None:
        self.namespace = namespace
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('quad_graph_client', context=self.context)
        self.executor = make_executor('single', context=self.context)
        self.executor.add_node(self.node)
        self.clients: dict[str, Any] = {}
        self.publishers: dict[str, Any] = {}

    def _name(self, relative: str) -> str:
        return f'{self.namespace.rstrip("/")}/{relative}' if self.namespace else relative

    def call_trigger(self, service: str, timeout_s: float = 15.0) -> Any:
        """Call a std_srvs/Trigger service (e.g. 'position_controller/takeoff'); its response."""
        return self._call(Trigger, service, Trigger.Request(), timeout_s)

    def change_state(self, node_name: str, transition: int, timeout_s: float = 15.0) -> bool:
        """Ask a managed node for a lifecycle transition (lifecycle_msgs/Transition id), as a
        lifecycle manager does; whether it succeeded. A request left unanswered is looked up
        with get_state and, if the node did not take it, asked again (GOAL_OF)."""
        request = ChangeState.Request(transition=Transition(id=transition))
        deadline = time.monotonic() + timeout_s
        while True:
            response = self._call(ChangeState, f'{node_name}/change_state', request, timeout_s, ANSWER_ATTEMPT_S)
            if response is not None:
                return response.success
            if self.lifecycle_state(node_name, max(deadline - time.monotonic(), 0.1)) == GOAL_OF[transition]:
                return True
            if time.monotonic() > deadline:
                raise GraphError(f'{node_name}/change_state did not answer within {timeout_s:g} s')

    def lifecycle_state(self, node_name: str, timeout_s: float = 15.0) -> str:
        """A managed node's state label (unconfigured, inactive, active, finalized); asked again
        while unanswered."""
        deadline = time.monotonic() + timeout_s
        while True:
            response = self._call(GetState, f'{node_name}/get_state', GetState.Request(), timeout_s, ANSWER_ATTEMPT_S)
            if response is not None:
                return response.current_state.label
            if time.monotonic() > deadline:
                raise GraphError(f'{node_name}/get_state did not answer within {timeout_s:g} s')

    def _call(self, srv_type: Any, service: str, request: Any, timeout_s: float, attempt_s: float | None = None) -> Any:
        """The response; with attempt_s, None when unanswered for that long (else GraphError)."""
        name = self._name(service)
        client = self.clients.get(name)
        if client is None:
            client = self.clients[name] = self.node.create_client(srv_type, name)
        if not client.wait_for_service(timeout_sec=timeout_s):
            raise GraphError(f'service {name} not found within {timeout_s:g} s')
        future = client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=attempt_s or timeout_s)
        if future.done():
            return future.result()
        client.remove_pending_request(future)
        if attempt_s is not None:
            return None
        raise GraphError(f'{name} did not answer within {timeout_s:g} s')

    def count_messages(self, topics: list[str]) -> dict[str, int]:
        """Count control messages on each topic from now on (the dict fills while spinning)."""
        counts = dict.fromkeys(topics, 0)
        for topic in topics:
            self.node.create_subscription(
                WrenchStamped, topic, lambda _m, t=topic: counts.__setitem__(t, counts[t] + 1), interfaces.MONITOR_QOS
            )
        return counts

    def spin_and(self, predicate: Callable[[], bool]) -> bool:
        """Take what arrived (at most 50 ms), then predicate()."""
        self.executor.spin_once(timeout_sec=0.05)
        return predicate()

    def publish(self, topic: str, msg: Any, wait_s: float = 10.0) -> None:
        """Publish msg on topic (reliable, depth 10) once a subscriber is matched."""
        name = self._name(topic)
        pub = self.publishers.get(name)
        if pub is None:
            pub = self.publishers[name] = self.node.create_publisher(type(msg), name, 10)
        deadline = time.monotonic() + wait_s
        while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        pub.publish(msg)
        self.executor.spin_once(timeout_sec=0.05)

    def set(self, node_name: str, values: dict[str, Any], timeout_s: float = 15.0) -> list[Any]:
        """One request (each value's type from Python), atomic: all values are taken or none;
        the SetParametersResults (one)."""
        target = self._name(node_name)
        client = self.clients.get(target)
        if client is None:
            client = self.clients[target] = AsyncParameterClient(self.node, target)
        if not client.wait_for_services(timeout_sec=timeout_s):
            raise GraphError(f'parameter services of {target} not found within {timeout_s:g} s')
        future = client.set_parameters_atomically([Parameter(k, value=v) for k, v in values.items()])
        self.executor.spin_until_future_complete(future, timeout_sec=timeout_s)
        if not future.done():
            raise GraphError(f'{target} did not answer set_parameters within {timeout_s:g} s')
        return [future.result().result]

    def close(self) -> None:
        self.executor.shutdown()
        if destroy_within(self.node.destroy_node, 'the graph client'):
            rclpy.try_shutdown(context=self.context)


# Fast DDS 2.14 can deadlock deleting a writer while its event thread expires the lease of a
# killed peer (eProsima/Fast-DDS issue 6502, seen once here beside four busy processes, 12 s
# after test_failsafes killed the plant): a runner gives up on such a node rather than hang.
DESTROY_WAIT_S = 10.0


def destroy_within(destroy: Callable[[], None], what: str, wait_s: float = DESTROY_WAIT_S) -> bool:
    """Run destroy (a node's destroy_node) in a daemon thread; False, with one line on stderr,
    if it has not returned within wait_s (the node is then left to the process's exit)."""
    worker = threading.Thread(target=destroy, daemon=True, name=f'destroy {what}')
    worker.start()
    worker.join(wait_s)
    if worker.is_alive():
        print(
            f'quad: destroying {what} did not finish within {wait_s:g} s (a DDS deadlock); left behind', file=sys.stderr
        )
        return False
    return True


@dataclass
class FlightView:
    """What an action run during a flight may use (fly(actions=...))."""

    domain: int
    monitor: Any
    launch: Any
    client: GraphClient

    def now(self) -> float:
        """The flight's clock (the monitor's), s."""
        return self.monitor.get_clock().now().nanoseconds * 1e-9


VEHICLE_TOPICS = (interfaces.CONTROL, interfaces.ODOM, interfaces.REFERENCE, interfaces.ATTITUDE_SETPOINT)


def fly(
    s: Scenario,
    mode: str,
    duration_s: float,
    workdir: Path | None = None,
    connect_timeout_s: float = 60.0,
    domain: int | None = None,
    namespace: str = '',
    extra_params: dict[str, dict[str, Any]] | None = None,
    rtf: float | None = None,
    record: str | os.PathLike | None = None,
    sync: bool = False,
    start_order: tuple[str, ...] | None = None,
    one_process: bool = False,
    actions: Sequence[tuple[float, Callable[[FlightView], Any]]] = (),
    progress: Callable[[float], None] | None = None,
    companions: Sequence[tuple[str, list[str]]] = (),
) -> Flight:
    """Fly scenario s over the ROS graph for duration_s seconds of flight (after connection).

    rtf: run every node on simulated time, the plant publishing /clock at this real-time
    factor (durations are then simulated seconds); None: wall time.
    record: a bag folder to create; the recorder runs as its own process, started before
    anything moves and stopped last, so the bag holds the whole flight.
    sync: synchronous simulated time (the plant advances when every due loop is done, as fast
    as the nodes go; the headless lockstep's schedule); rtf is then ignored.
    start_order: the three nodes' names in the order to start them (on sync any order flies the
    same flight; on other clocks the default order keeps the monitor from missing the start).
    one_process: the three nodes in one process, spun by one executor (quad_cascade vehicle).
    actions: (t, fn) pairs: fn(FlightView) is called once the flight's clock passes t seconds
    after the window opened (e.g. a ros2 param set, or killing a node); Flight.actions holds
    (when it ran, what it returned). progress(share of the flight flown) while it flies.
    companions: (name, argv) of other processes on the flight's domain (a planner, a player),
    started once the vehicle's nodes run, before the window opens, and stopped before them; an
    action may kill and restart them by name (FlightView.launch)."""
    if sync:
        rtf = None
    workdir = Path(workdir or tempfile.mkdtemp(prefix=f'quad-fly-{mode}-'))
    workdir.mkdir(parents=True, exist_ok=True)
    params_file = write_parameters(s, mode, workdir, namespace, rtf, extra_params, sync, record is not None, duration_s)
    commands = node_commands(params_file, workdir, namespace, rtf is not None or sync, record, one_process, sync)
    if start_order is not None and not one_process:
        rank = {name: k for k, name in enumerate(('recorder', *start_order))}
        commands.sort(key=lambda c: rank[c[0]])
    with domain_lease(domain) as dom, MonitorSession(dom, namespace, rtf is not None or sync, sync=sync) as monitor:
        launch = Launch(graph_env(dom), workdir, connect_timeout_s)
        window = FlightWindow(s, dom, duration_s, rtf, sync, record is not None)
        setter = GraphClient(dom, namespace) if actions else None
        done = window.fly(launch, monitor, setter, commands, actions, companions, progress)
        data, transmissions = observed(monitor, sync)
    return window.outcome(mode, data, transmissions, launch, workdir, record, extra_params, done)


@dataclass
class FlightWindow:
    """One flight's window on the graph: start the processes, fly duration_s from the window's
    opening (running the actions on the way), stop them in order (fly's arguments)."""

    s: Scenario
    domain: int
    duration_s: float
    rtf: float | None
    sync: bool
    recording: bool
    t_start: float = 0.0
    t_end: float = 0.0

    def fly(
        self,
        launch: Launch,
        monitor: Any,
        setter: GraphClient | None,
        commands: list,
        actions: Sequence[tuple[float, Callable[[FlightView], Any]]],
        companions: Sequence[tuple[str, list[str]]],
        progress: Callable[[float], None] | None,
    ) -> list[tuple[float, Any]]:
        """The actions run, as (flight clock when each ran, what it returned)."""
        try:
            launch.start_in_order(commands, monitor, self.recording, self.sync)
            for name, cmd in companions:
                launch.spawn(name, cmd)
                launch.companions.append(name)
            self.t_start = launch.wait_for_window(monitor)
            if self.sync:  # the plant's clock starts at 0 once every loop and observer listens
                self.t_start = 0.0
            self.t_end = self.t_start + self.duration_s
            scheduled = [(self.t_start + t, fn) for t, fn in sorted(actions, key=lambda a: a[0])]
            view = FlightView(self.domain, monitor, launch, setter)
            # On sync the plant's clock passes the end only once the last instant is complete.
            end = self.t_end + (0.5 * self.s.physics_dt if self.sync else 0.0)
            done = launch.fly_until(monitor, end, self.duration_s, self.rtf, self.sync, scheduled, view, progress)
            if self.sync:
                catch_up(monitor, sync_instants(self.s, self.duration_s))
                if self.recording:
                    recorder_catch_up(monitor)
            launch.stop_in_order(self.recording)
        finally:
            launch.stop_all()
            if setter is not None:
                setter.close()
        return done

    def outcome(
        self,
        mode: str,
        data: dict,
        transmissions: dict,
        launch: Launch,
        workdir: Path,
        record: str | os.PathLike | None,
        extra_params: dict[str, dict[str, Any]] | None,
        done: list[tuple[float, Any]],
    ) -> Flight:
        """The flight scored from what was heard and what the nodes wrote at exit."""
        stats = read_node_stats(workdir)
        if stats.get('attitude_controller'):
            # The sender's own count at exit is complete even if its last diagnostic was missed.
            counters = {k: v for k, v in stats['attitude_controller'].items() if k != 'loop'}
            transmissions = {**transmissions, **counters}
        # On sync the flight is the headless run: scored as ./quad sim scores it, against the
        # scenario's reference itself at every instant (unless the test changed the position loop).
        changed_outer = 'position_controller' in (extra_params or {})
        reference_at = scenario_reference(self.s) if self.sync and not changed_outer else None
        report = flight_report_of(
            self.s, mode, data, transmissions, self.t_start, self.t_end, self.rtf, launch, stats, record, reference_at
        )
        if self.sync:
            report['clock'] = 'synchronous'
            report['sync'] = (stats.get('plant') or {}).get('sync')
        return Flight(report, launch.codes, stats, workdir, [(t - self.t_start, out) for t, out in done])


def observed(monitor: Any, sync: bool) -> tuple[dict, dict]:
    """What the monitor heard (per topic) and counted (transmissions)."""
    data = monitor.snapshot()
    if sync:
        # On synchronous time a message belongs to the instant it is stamped with; when it
        # reached a monitor that lags behind the flight says nothing about the flight.
        data = {topic: (stamp, wall, stamp, values) for topic, (_, wall, stamp, values) in data.items()}
    return data, dict(monitor.transmissions)


def write_parameters(
    s: Scenario,
    mode: str,
    workdir: Path,
    namespace: str,
    rtf: float | None,
    extra_params: dict[str, dict[str, Any]] | None,
    sync: bool = False,
    recording: bool = False,
    duration_s: float = 0.0,
) -> Path:
    """The scenario as one --params-file for the three nodes (simulated time and stats paths set)."""
    params = node_parameters(s, mode)
    if sync:
        for node in params.values():
            node.update(use_sim_time=True, sync=True)
        # Both loops, the runner's monitor and the recorder hear odometry from t = 0.
        params['plant']['sync_subscribers'] = 3 + int(recording)
        params['plant']['sync_stop_s'] = float(duration_s)
    params['plant']['stats_path'] = str(workdir / 'plant_stats.json')
    params['attitude_controller']['stats_path'] = str(workdir / 'attitude_stats.json')
    params['position_controller']['stats_path'] = str(workdir / 'position_stats.json')
    # Each loop's first sample waits for its output's readers: the next loop or the plant, the
    # runner's monitor and the recorder, so none of them misses the start of the flight (a
    # built-in reference starts on the plant's vehicle_state, not on a reader of control).
    params['position_controller']['wait_readers'] = 2 + int(recording)
    params['attitude_controller']['wait_readers'] = 2 + int(recording)
    if rtf is not None:
        for node in params.values():
            node['use_sim_time'] = True
        params['plant']['real_time_factor'] = float(rtf)
    for node, extra in (extra_params or {}).items():
        params[node].update(extra)
    params['attitude_controller'].update(share_command_timeout(params))
    check_watchdog(params)
    params_file = workdir / 'params.yaml'
    params_file.write_text(yaml.safe_dump(as_params_file(params, namespace), sort_keys=False))
    return params_file


def node_commands(
    params_file: Path,
    workdir: Path,
    namespace: str,
    simulated: bool,
    record: str | os.PathLike | None,
    one_process: bool = False,
    sync: bool = False,
) -> list[tuple[str, list[str]]]:
    """(name, argv) of every process in start order: the recorder first when recording."""
    ns_args = ['-r', f'__ns:={namespace}'] if namespace else []
    processes = (VEHICLE,) if one_process else CASCADE
    commands = [
        (
            spec.name,
            [executable(spec.package, spec.executable), '--ros-args', '--params-file', str(params_file), *ns_args],
        )
        for spec in processes
    ]
    if record is not None:
        rec = {
            'output': str(Path(record).resolve()),
            'topics': [t for t, _ in RECORDED],
            'types': [ty for _, ty in RECORDED],
        }
        rec['stats_path'] = str(workdir / 'recorder_stats.json')
        if simulated:
            rec['use_sim_time'] = True
        if sync:  # the flight does not wait for the recorder: it queues as much as the writers keep
            rec['queue_depth'] = interfaces.SYNC_HISTORY
        rec_file = workdir / 'recorder.yaml'
        rec_file.write_text(yaml.safe_dump(as_params_file({'recorder': rec}, namespace), sort_keys=False))
        argv = [
            executable(RECORDER.package, RECORDER.executable),
            '--ros-args',
            '--params-file',
            str(rec_file),
            *ns_args,
        ]
        commands.insert(0, ('recorder', argv))
    return commands


class MonitorSession:
    """The in-process monitor node on its own rclpy context, spun on a background thread."""

    def __init__(self, domain: int, namespace: str, simulated: bool, sync: bool = False) -> None:
        self.domain, self.namespace, self.simulated, self.sync = domain, namespace, simulated, sync

    def __enter__(self) -> Any:
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=self.domain, signal_handler_options=SignalHandlerOptions.NO)
        self.monitor = Monitor(self.namespace, context=self.context, use_sim_time=self.simulated, sync=self.sync)
        self.executor = make_executor('events', context=self.context)
        self.executor.add_node(self.monitor)
        self.spinning = threading.Event()
        self.spinning.set()
        self.spinner = threading.Thread(target=self._spin, daemon=True)
        self.spinner.start()
        return self.monitor

    def _spin(self) -> None:
        while self.spinning.is_set() and self.context.ok():
            self.executor.spin_once(timeout_sec=0.05)

    def __exit__(self, *exc: Any) -> None:
        self.spinning.clear()
        self.spinner.join(timeout=2.0)
        self.executor.shutdown()
        if destroy_within(self.monitor.destroy_node, 'the monitor'):
            rclpy.try_shutdown(context=self.context)


class Launch:
    """The processes of one flight: started in order, watched, stopped by their own pids."""

    def __init__(self, env: dict[str, str], workdir: Path, connect_timeout_s: float) -> None:
        self.env, self.workdir, self.connect_timeout_s = env, workdir, connect_timeout_s
        self.procs: list[Proc] = []
        self.commands: dict[str, list[str]] = {}
        self.killed: dict[str, int] = {}  # name -> how many times an action killed it
        self.companions: list[str] = []  # fly(companions=...): a planner or player may end first
        self.codes: dict[str, int] = {}
        self.timings: dict[str, Any] = {}
        self.t_launch = time.monotonic()
        self.deadline = self.t_launch + connect_timeout_s

    def check_alive(self, when: str) -> None:
        for p in self.procs:
            if p.popen.poll() is None or p.name in self.killed:
                continue
            if not (p.name in self.companions and p.popen.returncode == 0):
                raise GraphError(f'{p.name} exited with code {p.popen.returncode} {when}:\n{p.log_tail()}')

    def wait_for(self, done: Any, what: str) -> None:
        while not done():
            self.check_alive('before the flight started')
            if time.monotonic() > self.deadline:
                raise GraphError(f'{what} within {self.connect_timeout_s:g} s; logs in {self.workdir}')
            time.sleep(0.02)

    def start_in_order(
        self, commands: list[tuple[str, list[str]]], monitor: Any, recording: bool, sync: bool = False
    ) -> None:
        """Recorder (subscribed before anything moves), plant, attitude loop, then the position
        loop once the monitor hears the plant and the attitude loop's publisher: nothing moves
        before the first setpoint, and the monitor must not miss the first commands. When
        recording, the position loop also waits until the recorder has matched the plant's and
        the attitude loop's publishers (its own /diagnostics): the writers match the recorder
        first, and beside four CPU-bound processes the recorder once matched them 2.3 s later,
        after the first 229 commands."""
        for name, cmd in commands:
            if name == 'plant' and recording:
                self.wait_for(lambda: monitor.recorder_ready([t for t, _ in RECORDED]), 'recorder not subscribed')
            if name == 'position_controller' and recording and {'plant', 'attitude_controller'} <= set(self.commands):
                self.wait_for(
                    lambda: monitor.recorder_matched([interfaces.ODOM, interfaces.CONTROL]),
                    'recorder not matched to the plant and the attitude loop',
                )
            if name == 'position_controller' and not sync:  # on sync the plant waits for every loop
                self.wait_for(
                    lambda: monitor.count(interfaces.ODOM) > 0 and monitor.count_publishers(interfaces.CONTROL) > 0,
                    'plant and attitude loop not discovered',
                )
            self.spawn(name, cmd)

    def spawn(self, name: str, cmd: list[str], log_name: str | None = None) -> None:
        self.commands[name] = cmd
        log_path = self.workdir / f'{log_name or name}.log'
        with open(log_path, 'w') as log:
            popen = subprocess.Popen(
                cmd,
                env=self.env,
                stdout=log,
                stderr=subprocess.STDOUT,
                stdin=subprocess.DEVNULL,
                start_new_session=True,
            )
        self.procs.append(Proc(name, popen, log_path))

    def kill(self, name: str) -> None:
        """SIGKILL a node mid-flight (a crash: nothing of it runs at exit); the flight goes on."""
        proc = next(p for p in reversed(self.procs) if p.name == name)
        self.killed[name] = self.killed.get(name, 0) + 1
        proc.popen.kill()
        proc.popen.wait()

    def restart(self, name: str, extra_args: Sequence[str] = ()) -> None:
        """Start a killed node again with the same command, extra_args appended (e.g. '-p',
        'output:=bag2' for a recorder, which never writes over its first bag); its log:
        <name>.restart<k>.log."""
        self.procs = [p for p in self.procs if p.name != name]
        command = self.commands[name]
        self.spawn(name, [*command, *extra_args], f'{name}.restart{self.killed[name]}')
        self.commands[name] = command
        del self.killed[name]

    def wait_for_window(self, monitor: Any) -> float:
        """The flight window opens once the monitor receives every topic (a new participant can
        take a second or two to be discovered); its start on the monitor's clock."""
        self.wait_for(lambda: all(monitor.count(t) > 0 for t in VEHICLE_TOPICS), 'not every topic heard')
        self.timings['connected_s'] = time.monotonic() - self.t_launch
        snap = monitor.snapshot()
        t_start = max(snap[t][0][0] for t in VEHICLE_TOPICS)
        self.timings['flight_started_before_window_s'] = t_start - snap[interfaces.CONTROL][0][0]
        return t_start

    def fly_until(
        self,
        monitor: Any,
        t_end: float,
        duration_s: float,
        rtf: float | None,
        sync: bool = False,
        actions: Sequence[tuple[float, Callable[[FlightView], Any]]] = (),
        view: FlightView | None = None,
        progress: Callable[[float], None] | None = None,
    ) -> list[tuple[float, Any]]:
        """Until the monitor's clock reaches t_end (on simulated time, however long that takes),
        running each action once its time has passed; records each process's CPU share
        meanwhile. Returns (clock time, result) of every action run."""
        pending, done = list(actions), []
        cpu0 = {p.name: cpu_seconds(p.popen.pid) for p in self.procs}
        cpu0['monitor'] = time.process_time()
        wall0 = time.monotonic()
        wall_deadline = wall0 + duration_s / (rtf or 1.0) * 3 + 30
        # Synchronous time runs as fast as the nodes go, far slower than real time on a busy
        # machine: it fails only when the clock stops moving for STALL_S.
        last_t, last_move = -1.0, wall0
        # A microsecond of slack: the plant's clock is a sum of physics steps, rounded to nanoseconds.
        while (now := monitor.get_clock().now().nanoseconds * 1e-9) < t_end - 1e-6:
            while pending and now >= pending[0][0]:
                done.append((now, pending.pop(0)[1](view)))
                now = monitor.get_clock().now().nanoseconds * 1e-9
            if now > last_t:
                last_t, last_move = now, time.monotonic()
            stalled = time.monotonic() - last_move > STALL_S
            if stalled if sync else time.monotonic() > wall_deadline:
                raise GraphError(f'the flight did not reach {duration_s:g} s of simulated time (at {now:.3f} s)')
            self.check_alive('during the flight')
            if progress is not None:
                progress(max(0.0, 1.0 - (t_end - now) / duration_s))
            time.sleep(0.05)
        wall = time.monotonic() - wall0
        cpu1 = {p.name: cpu_seconds(p.popen.pid) for p in self.procs}
        cpu1['monitor'] = time.process_time()
        self.timings['cpu_pct'] = {
            k: (100.0 * (cpu1[k] - cpu0[k]) / wall if cpu1[k] is not None and cpu0[k] is not None else None)
            for k in cpu0
        }
        return done

    def stop_in_order(self, recording: bool) -> None:
        """The attitude loop first, until its last command is out (no command after the end;
        stop_commanding), then position loop, plant and companions at once (the plant's motor
        watchdog would cut the motors if it outlived the last command by its timeout, and a
        position loop that outlived its planner by its reference timeout would hold the
        reference as if the planner had failed), then the recorder."""
        by_name = {p.name: p for p in self.procs}
        t_stop = time.monotonic()
        companions = [by_name[n] for n in self.companions if n in by_name]
        self.codes = {}
        if VEHICLE_PROCESS in by_name:
            self.codes |= stop([by_name[VEHICLE_PROCESS], *companions], together=True)
        else:
            attitude = by_name['attitude_controller']
            stop_commanding([(attitude, self.workdir / 'attitude_stats.json')])
            self.codes |= stop([by_name['position_controller'], by_name['plant'], *companions], together=True)
            self.codes[attitude.name] = wait_exit(attitude)
        if recording:
            self.codes |= stop([by_name['recorder']])
        self.timings['stop_s'] = time.monotonic() - t_stop
        time.sleep(0.2)  # let the final transmission counters arrive

    def stop_all(self) -> None:
        """Whatever still runs (after a failure too); keeps the codes of an orderly stop."""
        self.codes = {**stop(self.procs), **self.codes}


def catch_up(monitor: Any, instants: int = 0) -> None:
    """On synchronous time, before any writer stops: wait while the monitor is still taking the
    commands the plant said it received (sync/done, once the flight is complete) and the true
    state of every one of the flight's instants. A busy machine can leave the monitor
    far behind the flight, and a writer that exits takes with it what it had not delivered.
    Gives up once nothing arrives for STALL_S (the report then shows what is missing)."""
    taken, last_move = -1, time.monotonic()

    def missing() -> tuple[bool, int]:
        control, truth = monitor.count(interfaces.CONTROL), monitor.count(interfaces.GROUND_TRUTH)
        expected = monitor.commands_of_the_flight()
        behind = expected is None or control < expected or truth < instants
        return behind, control + truth

    while (state := missing())[0]:
        if state[1] > taken:
            taken, last_move = state[1], time.monotonic()
        if time.monotonic() - last_move > STALL_S:
            return
        time.sleep(0.05)


# What a sync flight's bag must hold before its writers stop: at least what the monitor took.
RECORDED_TOPICS = (interfaces.CONTROL, interfaces.REFERENCE, interfaces.ATTITUDE_SETPOINT, interfaces.ODOM)
RECORDER_STALL_S = 10.0  # ten of the recorder's reports without a new message: it has stopped


def recorder_catch_up(monitor: Any) -> None:
    """On synchronous time, after catch_up: wait while the recorder's count (its /diagnostics,
    once a second) of a vehicle topic is below the monitor's. A flight faster than real time
    can leave the recorder's readers behind as it ends (seen: a 6 s bag without its last 1.8 s
    of control and reference, nothing counted as missed), and a writer that exits takes with it
    what it had not delivered. Gives up after RECORDER_STALL_S without progress (the bag's own
    counts then show what is missing)."""
    recorded, last_move = -1, time.monotonic()
    while True:
        counts = [(monitor.recorder_recorded(t), monitor.count(t)) for t in RECORDED_TOPICS]
        if all(have >= want for have, want in counts):
            return
        total = sum(have for have, _ in counts)
        if total > recorded:
            recorded, last_move = total, time.monotonic()
        if time.monotonic() - last_move > RECORDER_STALL_S:
            return
        time.sleep(0.05)


def sync_instants(s: Scenario, duration_s: float) -> int:
    """The instants of a synchronous flight of duration_s: where a loop is due, from 0 to the end."""
    n_outer = _steps(1.0 / s.outer_rate_hz, s.physics_dt, 'outer loop')
    n_inner = _steps(1.0 / s.inner_rate_hz, s.physics_dt, 'inner loop')
    k = np.arange(int(round(duration_s / s.physics_dt)) + 1)
    return int(np.sum((k % n_outer == 0) | (k % n_inner == 0)))


def read_node_stats(workdir: Path) -> dict[str, Any]:
    """The JSON counters the nodes write at exit (None if a node wrote none); the recorder's
    when the flight was recorded."""
    stats = {}
    recorder = workdir / 'recorder_stats.json'
    for name, path in (
        ('plant', workdir / 'plant_stats.json'),
        ('attitude_controller', workdir / 'attitude_stats.json'),
        ('position_controller', workdir / 'position_stats.json'),
        *((('recorder', recorder),) if recorder.exists() else ()),
    ):
        try:
            stats[name] = json.loads(path.read_text())
        except (OSError, ValueError):
            stats[name] = None
    return stats


def recorder_missed(stats: dict[str, Any], topic: str) -> int:
    """Messages on topic the recorder knows were sent and never reached it (from the senders'
    sequence numbers: before its first message and in gaps); 0 if nothing was recorded."""
    rec = stats.get('recorder') or {}
    return int((rec.get('missed_before_first') or {}).get(topic, 0) + (rec.get('missed_in_gaps') or {}).get(topic, 0))


def scenario_reference(s: Scenario) -> Callable[[np.ndarray], np.ndarray]:
    """The reference positions (N, 3) of scenario s at times t, as the headless run samples them."""
    reference = make_reference(s.reference, s.reference_params)
    return lambda t: np.array([reference.sample(float(ti)).position for ti in t]).reshape(len(t), 3)


def flight_report_of(
    s: Scenario,
    mode: str,
    data: dict,
    transmissions: dict,
    t_start: float,
    t_end: float,
    rtf: float | None,
    launch: Launch,
    stats: dict[str, Any],
    record: str | os.PathLike | None,
    reference_at: Callable[[np.ndarray], np.ndarray] | None = None,
) -> dict[str, Any]:
    """The metrics of what the monitor received in the window, with clock, exit codes,
    latency and timings (docs/cli.md: JSON keys)."""
    report = flight_report(data, transmissions, s.transient_s, mode, t_start, t_end, reference_at)
    report['scenario'] = s.name
    report['clock'] = 'simulated' if rtf is not None else 'wall'
    report['exit_codes'] = launch.codes
    plant_stats = stats.get('plant') or {}
    report['latency_s'] = {'p50': plant_stats.get('latency_p50_s'), 'p99': plant_stats.get('latency_p99_s')}
    report['plant_rtf'] = plant_stats.get('rtf')
    report['timings'] = launch.timings
    # Missed samples are measured, never hidden: each loop's own count of its sampling instants.
    report['loops'] = {
        name: (stats.get(name) or {}).get('loop') for name in ('position_controller', 'attitude_controller')
    }
    report['failsafe'] = failsafe_report(stats)
    if record is not None:
        report['bag'] = str(Path(record).resolve())
    return report


def failsafe_report(stats: dict[str, Any]) -> dict[str, Any]:
    """What each node's failsafe did (docs/failsafes.md), from the counters it wrote at exit."""
    att = stats.get('attitude_controller') or {}
    plant = stats.get('plant') or {}
    return {
        'attitude_controller': {k.removeprefix('failsafe_'): v for k, v in att.items() if k.startswith('failsafe_')},
        'position_controller': (stats.get('position_controller') or {}).get('failsafe'),
        'plant': {k: plant.get(k) for k in ('state', 'motors_off', 'fallback_descents', 'crashed')},
    }
