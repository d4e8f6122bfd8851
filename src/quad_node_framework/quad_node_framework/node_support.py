"""What every node of the suite shares: parameters declared from the core's schemas (with
descriptors and ranges), live parameters (``ros2 param set``) checked as at start, a one-line exit
on bad parameters, and the rclpy ``main()`` idiom."""

from __future__ import annotations

import cProfile
import dataclasses
import faulthandler
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Mapping
from typing import Any, TypeVar

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    ParameterType,
    SetParametersResult,
)
from rclpy.clock import Clock, ClockType, JumpThreshold
from rclpy.duration import Duration
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException, ParameterException
from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.qos import ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Header

from quad_core.params import ParameterError, build, check_field, fields_of
from quad_core.timing import LoopTiming
from quad_msgs_util import interfaces, odometry_cdr
from quad_node_framework.exit_timer import exit_later
from quad_node_framework.lifecycle import ManagedNode

_BIG = 1.0e300
T = TypeVar('T')
SPIN_WAKE_S = 0.1


class StartupError(Exception):
    """The node cannot start; the message is the one line the user sees."""


def _descriptor(f: dataclasses.Field, default: Any, live: bool) -> ParameterDescriptor:
    """Type, range and choices of one field; read-only unless the node takes it live."""
    meta = f.metadata
    d = ParameterDescriptor(description=meta['description'], read_only=not live)
    lo, hi, choices = meta['lo'], meta['hi'], meta['choices']
    if isinstance(default, bool):
        d.type = ParameterType.PARAMETER_BOOL
    elif isinstance(default, str):
        d.type = ParameterType.PARAMETER_STRING
        if choices:
            d.additional_constraints = 'one of: ' + ', '.join(choices)
    elif isinstance(default, (tuple, list)) and default and all(isinstance(x, str) for x in default):
        d.type = ParameterType.PARAMETER_STRING_ARRAY
    elif isinstance(default, (tuple, list)):
        d.type = ParameterType.PARAMETER_DOUBLE_ARRAY
        if lo is not None or hi is not None:
            d.additional_constraints = (
                f'each element in [{lo if lo is not None else "-inf"}, {hi if hi is not None else "inf"}]'
            )
    elif isinstance(default, int):
        d.type = ParameterType.PARAMETER_INTEGER
        if lo is not None and hi is not None:
            d.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
    else:
        d.type = ParameterType.PARAMETER_DOUBLE
        if lo is not None or hi is not None:
            d.floating_point_range = [
                FloatingPointRange(
                    from_value=float(lo if lo is not None else -_BIG),
                    to_value=float(hi if hi is not None else _BIG),
                    step=0.0,
                )
            ]
    return d


def _default_of(f: dataclasses.Field) -> Any:
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    return f.default


def declare(
    node: Node,
    name: str,
    default: Any,
    description: str,
    lo: float | None = None,
    hi: float | None = None,
    choices: tuple[str, ...] | None = None,
    on_change: Callable[[Any], None] | None = None,
    length: int | None = None,
    check: Callable[[Any], None] | None = None,
) -> Any:
    """Declare one parameter with a descriptor and return its validated value. With on_change
    the parameter is live: a valid ``ros2 param set`` calls on_change(new value); without, it
    is read-only. length: the number of values a list parameter must have. check: a rule
    beyond the field's own (raising ParameterError), held at start and for every live set."""
    meta = {'description': description, 'lo': lo, 'hi': hi, 'choices': choices, 'length': length}
    field = dataclasses.field(default=default, metadata=meta)
    field.name = name
    value = _declare_field(node, name, field, default, live=on_change is not None)
    make = _checked_by(check, lambda values: values[name])
    _start_check(make, {name: value})
    if on_change is not None:
        node.live.add('', {name: (field, default)}, {name: value}, make, on_change)
    return value


def _checked_by(check: Callable[[Any], None] | None, make: Callable[[dict], Any]) -> Callable[[dict], Any]:
    """make, followed by check on what it made (the live-set handler refuses what check raises)."""
    if check is None:
        return make

    def made_and_checked(values: dict) -> Any:
        made = make(values)
        check(made)
        return made

    return made_and_checked


def _start_check(make: Callable[[dict], Any], values: dict) -> Any:
    try:
        return make(values)
    except ParameterError as e:
        raise StartupError(f'parameter {e}') from None


def _declare_field(node: Node, name: str, f: dataclasses.Field, default: Any, live: bool = False) -> Any:
    value = list(default) if isinstance(default, tuple) else default
    if node.has_parameter(name):  # declared by an earlier configure (a managed node): its value stands
        return _checked(name, f, default, node.get_parameter(name).value)
    try:
        p = node.declare_parameter(name, value, _descriptor(f, default, live))
    except InvalidParameterValueException as e:
        given = node._parameter_overrides.get(name)  # rclpy's range refusal: say it as the schema says it
        if given is not None:
            _checked(name, f, default, given.value)
        raise StartupError(f'parameter {name}: {_one_line(e)}') from None
    except (InvalidParameterTypeException, ParameterException) as e:
        raise StartupError(f'parameter {name}: {_one_line(e)}') from None
    return _checked(name, f, default, p.value)


def _checked(name: str, f: dataclasses.Field, default: Any, v: Any) -> Any:
    """A declared or set value in the field's Python type, checked by the schemas' one rule
    (``quad_core.params.check_field``), or StartupError with its one line."""
    if isinstance(default, float) and isinstance(v, int) and not isinstance(v, bool):
        v = float(v)
    if isinstance(default, tuple):
        v = tuple(str(x) for x in v) if default and isinstance(default[0], str) else tuple(float(x) for x in v)
    try:
        return check_field(f, v, name)
    except ParameterError as e:
        raise StartupError(f'parameter {e}') from None


def declare_schema(
    node: Node,
    schema: type,
    prefix: str,
    overrides: dict | None = None,
    on_change: Callable[[Any], None] | None = None,
    check: Callable[[Any], None] | None = None,
) -> Any:
    """Declare every field of a core Params dataclass as '<prefix><field>' and build it. With
    on_change the fields are live: a valid set (checked field by field and as a whole, as at
    start) calls on_change(new Params); without, they are read-only. check: a rule beyond the
    schema's (raising ParameterError) on the built Params, held at start and live alike."""
    values, fields = {}, {}
    for f in fields_of(schema):
        default = (overrides or {}).get(f.name, _default_of(f))
        values[f.name] = _declare_field(node, prefix + f.name, f, default, live=on_change is not None)
        fields[prefix + f.name] = (f, default)
    make = _checked_by(check, lambda v: build(schema, v, prefix))
    built = _start_check(make, values)
    if on_change is not None:
        node.live.add(prefix, fields, values, make, on_change)
    return built


def declare_settings(
    node: Node,
    schema: type[T],
    choices: Mapping[str, tuple[str, ...]] | None = None,
    live: Mapping[str, Callable[[Any], None]] | None = None,
    checks: Mapping[str, Callable[[Any], None]] | None = None,
) -> T:
    """A node's own settings from one schema (docs/parameters.md): each field declared under its
    own name, in the schema's order, and the schema built from them. choices: the allowed values
    of a field known only at run time (the registered parts). A field named in live takes
    ``ros2 param set``, and a valid set calls live[name](value); the others are read-only.
    checks[name]: a rule beyond the field's (raising ParameterError), held at start and live."""
    choices, live, checks = choices or {}, live or {}, checks or {}
    named = {f.name for f in fields_of(schema)}
    unknown = sorted((set(choices) | set(live) | set(checks)) - named)
    if unknown:
        raise TypeError(f'{schema.__name__} has no setting {unknown[0]}')
    values = {}
    for f in fields_of(schema):
        if f.name in choices:
            f = _with_choices(f, choices[f.name])
        default = _default_of(f)
        value = _declare_field(node, f.name, f, default, live=f.name in live)
        make = _checked_by(checks.get(f.name), lambda v, name=f.name: v[name])
        values[f.name] = _start_check(make, {f.name: value})
        if f.name in live:
            node.live.add('', {f.name: (f, default)}, {f.name: value}, make, live[f.name])
    return _start_check(lambda v: build(schema, v), values)


def _with_choices(f: dataclasses.Field, choices: tuple[str, ...]) -> dataclasses.Field:
    """A copy of field f whose allowed values are choices."""
    copy = dataclasses.field(default=_default_of(f), metadata={**f.metadata, 'choices': tuple(choices)})
    copy.name = f.name
    return copy


@dataclasses.dataclass
class _LiveGroup:
    prefix: str
    fields: dict[str, tuple[dataclasses.Field, Any]]  # full name -> (field, default)
    values: dict[str, Any]  # field name -> current value
    make: Callable[[dict], Any]
    apply: Callable[[Any], None]


class LiveParameters:
    """The parameters a running node takes from ``ros2 param set`` (docs/parameters.md, "Live
    parameters"): each value is checked as at start, then each group as a whole; one invalid
    value refuses the whole request with the start's one-line reason, and nothing changes."""

    def __init__(self, node: Node) -> None:
        self.node = node
        self.groups: dict[str, _LiveGroup] = {}
        self.changes = 0
        # A managed node while inactive: a group's whole-group rules wait for activate, so a
        # manager may set related values one by one in any order (docs/lifecycle.md).
        self.defer_group_rules = False
        self.deferred: dict[int, _LiveGroup] = {}
        node.add_on_set_parameters_callback(self.on_set)

    def forget_groups(self) -> None:
        self.groups.clear()
        self.deferred.clear()

    def apply_deferred(self) -> str | None:
        """Build and apply every deferred group; the first that fails its rules is the one line
        returned, and nothing is applied."""
        try:
            built = [(g, g.make(g.values)) for g in self.deferred.values()]
        except ParameterError as e:
            return f'parameter {_one_line(e)}'
        for group, value in built:
            group.apply(value)
        self.deferred.clear()
        return None

    def add(self, prefix: str, fields: dict, values: dict, make: Callable, apply: Callable) -> None:
        group = _LiveGroup(prefix, fields, dict(values), make, apply)
        for name in fields:
            self.groups[name] = group

    def on_set(self, parameters: list) -> SetParametersResult:
        pending: dict[int, tuple[_LiveGroup, dict]] = {}
        try:
            for p in parameters:
                group = self.groups.get(p.name)
                if group is None:  # being declared, or a read-only one (rclpy refused it before)
                    continue
                f, default = group.fields[p.name]
                changes = pending.setdefault(id(group), (group, {}))[1]
                changes[p.name[len(group.prefix) :]] = _checked(p.name, f, default, p.value)
            if self.defer_group_rules:
                return self._defer(pending)
            built = [(g, c, g.make({**g.values, **c})) for g, c in pending.values()]
        except StartupError as e:
            return SetParametersResult(successful=False, reason=str(e))
        except ParameterError as e:
            return SetParametersResult(successful=False, reason=f'parameter {_one_line(e)}')
        for group, changes, value in built:
            group.values.update(changes)
            group.apply(value)
            self.changes += 1
            said = ', '.join(f'{group.prefix}{k}={v!r}' for k, v in changes.items())
            self.node.get_logger().info(f'parameter set: {said}')
        return SetParametersResult(successful=True)

    def _defer(self, pending: dict) -> SetParametersResult:
        """Inactive: a group valid as a whole is applied now, one that is not waits for activate."""
        for group, changes in pending.values():
            group.values.update(changes)
            said = ', '.join(f'{group.prefix}{k}={v!r}' for k, v in changes.items())
            try:
                value = group.make(group.values)
            except ParameterError as e:
                self.deferred[id(group)] = group
                self.node.get_logger().warning(f'parameter set: {said} (activate will refuse: {_one_line(e)})')
                continue
            self.deferred.pop(id(group), None)
            group.apply(value)
            self.changes += 1
            self.node.get_logger().info(f'parameter set: {said}')
        return SetParametersResult(successful=True)


def _one_line(e: BaseException) -> str:
    return ' '.join(str(e).split())


class _StopRequest:
    """Set by SIGINT/SIGTERM; the spin loop checks it between callbacks.

    Raising from the handler instead could land inside rclpy's C++ message conversion and
    surface as a RuntimeError there (seen); a flag is only read where it is safe."""

    requested = False

    @classmethod
    def handler(cls, signum: int, frame: Any) -> None:
        cls.requested = True


def make_executor(kind: str = 'events', context: Any = None) -> Any:
    """rclpy's EventsExecutor where it exists (Jazzy: rclpy.experimental; measured here to cut a
    node's CPU by a third and its latency by a quarter at the same rates), else the
    SingleThreadedExecutor. kind='single' (needed for raw subscriptions, which the
    EventsExecutor of Jazzy cannot take) or QUAD_EXECUTOR=single forces the classic one;
    kind='multi' is the MultiThreadedExecutor."""
    if kind == 'multi':  # callbacks that wait for a service's response (the lifecycle manager)
        return MultiThreadedExecutor(context=context)
    if kind == 'events' and os.environ.get('QUAD_EXECUTOR', 'events') == 'events':
        try:
            from rclpy.experimental import EventsExecutor

            return EventsExecutor(context=context)
        except ImportError:
            pass
    return SingleThreadedExecutor(context=context)


def stop_requested() -> bool:
    """True once SIGINT or SIGTERM arrived (for nodes that run their own loop)."""
    return _StopRequest.requested


def run_node(
    factory: Callable[[], Node | list[Node]],
    args: list[str] | None = None,
    loop: Callable[[Node, Any], None] | None = None,
    executor_kind: str = 'events',
) -> int:
    """rclpy main idiom: init, build, spin; SIGINT or SIGTERM shut down cleanly with exit 0;
    a StartupError or bad parameter prints one line and exits 2; a node's exit_code attribute,
    if set, is the exit code after a clean stop. loop(node, executor), if
    given, replaces the plain spin (it must return once stop_requested()). A factory may
    return several nodes: they share the process and its executor (composition), and each is
    closed in turn. Once every node was shut down by its lifecycle manager, the process exits.

    rclpy's own signal handlers would invalidate the context before the node could publish its
    final counters, so the signals set a flag here instead; the spin loop wakes at least every
    SPIN_WAKE_S to look at it.

    With QUAD_PROFILE=DIR in the environment the process runs under cProfile and writes
    DIR/<node name>.prof on exit (docs/results.md: where a sample's time goes)."""
    profiler = _start_profile()

    # A process that does not stop can be asked where it is: SIGUSR1 prints every thread's stack
    # (the runner sends it before it kills a node that outlived its stop timeout).
    faulthandler.register(signal.SIGUSR1, all_threads=True)
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    _StopRequest.requested = False
    signal.signal(signal.SIGINT, _StopRequest.handler)
    signal.signal(signal.SIGTERM, _StopRequest.handler)
    nodes: list[Node] = []
    name = _program()
    code = 0
    executor = make_executor(executor_kind)
    try:
        built = factory()
        nodes = list(built) if isinstance(built, (list, tuple)) else [built]
        name = '+'.join(n.get_name() for n in nodes)
        for node in nodes:
            executor.add_node(node)
        if loop is not None:
            loop(nodes[0], executor)
        else:
            while rclpy.ok() and not _StopRequest.requested and not _all_finalized(nodes):
                executor.spin_once(timeout_sec=SPIN_WAKE_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (StartupError, ParameterError) as e:
        print(f'{name}: {_one_line(e)}', file=sys.stderr)
        code = 2
    finally:
        code = _shut_down(nodes, executor, name, code, profiler)
    return code


def _start_profile() -> Any:
    """A running cProfile.Profile with QUAD_PROFILE=DIR in the environment, else None."""
    if not os.environ.get('QUAD_PROFILE'):
        return None

    profiler = cProfile.Profile()
    profiler.enable()
    return profiler


def _shut_down(nodes: list[Node], executor: Any, name: str, code: int, profiler: Any) -> int:
    """Close the nodes, tear the middleware down within its deadline, write the profile; the
    exit code (a node's error in close() is raised once everything is down)."""
    errors = _finish(nodes)
    # A node that failed at its job but kept running (a recorder whose disk filled) says so here.
    code = code or (1 if errors else 0) or max((getattr(n, 'exit_code', 0) for n in nodes), default=0)
    _teardown_deadline(name, code)
    # The executor lets go of the nodes' entities before they are destroyed, so none is
    # finalised from inside the executor's shutdown (where the one hang of the plant that
    # printed its stacks was, docs/reliability.md: a node that does not exit).
    executor.shutdown()
    _destroy(nodes, executor)
    rclpy.try_shutdown()
    if profiler is not None:
        profiler.disable()
        profiler.dump_stats(os.path.join(os.environ['QUAD_PROFILE'], f'{name}.prof'))
    if errors:
        raise errors[0]
    return code


def _all_finalized(nodes: list[Node]) -> bool:
    """Every node of the process was shut down by its lifecycle manager: the process exits."""
    return all(getattr(n, 'finalized', False) for n in nodes)


TEARDOWN_DEADLINE_S = 4.0
HELD_INTERPRETER_GRACE_S = 1.0  # then the stacks from faulthandler's thread, and the exit 0.5 s later


def _teardown_deadline(name: str, code: int) -> None:
    """Once the nodes' work is done (final counters, stats, a closed bag), the middleware's
    teardown gets TEARDOWN_DEADLINE_S: a node that hangs in it prints its stacks and exits with
    the code of its work (docs/reliability.md, a node that does not exit). If the hang holds
    the interpreter, so that no Python thread can run, faulthandler's thread still prints the
    stacks and a timer of libc's exits with that code (exit_timer); where there is no such timer,
    faulthandler exits 1."""

    def expire() -> None:
        print(
            f'{name}: teardown did not finish in {TEARDOWN_DEADLINE_S:g} s; stacks follow, exit {code}', file=sys.stderr
        )
        faulthandler.dump_traceback(all_threads=True)
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)

    timer = threading.Timer(TEARDOWN_DEADLINE_S, expire)
    timer.daemon = True
    timer.start()
    held = TEARDOWN_DEADLINE_S + HELD_INTERPRETER_GRACE_S
    if exit_later(held + 0.5, code):
        faulthandler.dump_traceback_later(held, exit=False)
    else:
        faulthandler.dump_traceback_later(held + 2.0, exit=True)


def _finish(nodes: list[Node]) -> list[Exception]:
    """close() every node (final counters, stats files); one that fails does not keep the
    others from closing. Returns the errors, raised once the process is torn down."""
    errors = []
    for node in nodes:
        try:
            if getattr(node, 'configured', True):  # a managed node left unconfigured has nothing to close
                node.close()
        except Exception as e:  # raised by run_node after the teardown
            errors.append(e)
    _deliver(nodes)
    return errors


DELIVERY_WAIT_S = 0.5  # for all of a process's reliable publishers together


def _deliver(nodes: list[Node]) -> None:
    """Give reliable readers up to DELIVERY_WAIT_S to acknowledge what this process sent: a
    writer that exits takes with it what it had not delivered, and a sample lost on the way is
    repaired only while its writer lives (seen: a bag one setpoint short of a two-minute flight
    beside four busy processes, with nothing counted as missed)."""
    deadline = time.monotonic() + DELIVERY_WAIT_S
    for node in nodes:
        for pub in list(node.publishers):
            left = deadline - time.monotonic()
            if left <= 0:
                return
            try:
                if pub.qos_profile.reliability == ReliabilityPolicy.RELIABLE:
                    pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))
            except Exception:  # a publisher already destroyed, or a context shut down
                continue


def _destroy(nodes: list[Node], executor: Any) -> None:
    for node in nodes:
        executor.remove_node(node)
        node.destroy_node()


def _program() -> str:
    return os.path.basename(sys.argv[0]) if sys.argv else 'node'


DIAGNOSTICS_PERIOD_S = 1.0
MISSED_WARN_SHARE = 0.01  # more missed samples than this is WARN (as ./quad fly warns)
DROP_LOG_PERIOD_S = 5.0  # one log line per kind of dropped input at most this often
# A forward step of the node clock larger than this is a jump (any step back is one): far above
# what a starved node sees between two readings of a paced simulated clock.
CLOCK_JUMP_FORWARD_S = 5.0


class QuadNode(ManagedNode, Node):
    """Base of the suite's nodes: counts input taken and dropped, keeps the latest odometry,
    publishes its status on /diagnostics, and has a close() hook that run_node calls once after
    spinning stops. A cascade node builds itself in configure() and may be managed (lifecycle)."""

    def __init__(self, name: str, **kwargs: Any) -> None:
        Node.__init__(self, name, **kwargs)
        self.live = LiveParameters(self)
        self.dropped: dict[str, int] = {}
        self._drop_logged: dict[str, float] = {}  # kind -> steady time of its last log line
        self.taken: dict[str, int] = {}
        self.publish_failed: dict[str, int] = {}  # topic -> publishes the middleware refused
        self._publish_fail_logged: dict[str, float] = {}
        self.publisher_conflicts: dict[str, int] = {}  # topic -> episodes with more than one
        self._conflicted: set[str] = set()
        self.clock_jumps = 0
        # Node-clock times a node keeps (s): moved with the clock when it jumps, so ages survive.
        self.clock_fields: list[str] = ['odom_rx']
        self.reset_inputs()
        self._start_diagnostics()
        self._watch_clock_jumps()

    def reset_inputs(self) -> None:
        """What a node knows of its inputs and its loop: nothing yet (at start, and after cleanup)."""
        self.meas = None
        self.odom_rx = -float('inf')  # node clock (s) at the last valid odometry
        self.odom_frame = ''
        self.timing: LoopTiming | None = None
        self.single_publisher_topics: list[str] = []  # command topics that must have one publisher
        self._last_sample_t: float | None = None
        self._outputs_matched = False

    def _watch_clock_jumps(self) -> None:
        """A clock that jumps (simulated time restarting with its plant, or leaping forward) is
        reported in one log line and counted; every kept node-clock time moves with it and the
        node re-initialises its controller (on_clock_jump), so no age turns negative or huge and
        no integrator sees the jump (docs/reliability.md, time)."""
        threshold = JumpThreshold(
            min_forward=Duration(seconds=CLOCK_JUMP_FORWARD_S), min_backward=Duration(nanoseconds=-1)
        )
        self._jump_handle = self.get_clock().create_jump_callback(threshold, post_callback=self._on_clock_jump)

    def _on_clock_jump(self, jump: Any) -> None:
        delta = jump.delta.nanoseconds * 1e-9
        if delta > 0 and getattr(self, 'sync', False):
            return  # synchronous time runs as fast as the loops: a loop that lagged reads it leap ahead
        for name in self.clock_fields:
            value = getattr(self, name)
            if value is not None:
                setattr(self, name, value + delta)
        if self._last_sample_t is None:
            return  # the first reading of a clock (a node that started late in a flight)
        self._last_sample_t += delta
        if self.timing is not None and self.timing.last_t is not None:
            self.timing.last_t += delta
        self.clock_jumps += 1
        self.get_logger().warning(f'clock jumped {delta:+.3f} s: controller re-initialised ({self.clock_jumps} so far)')
        if self.configured:
            self.on_clock_jump(delta)

    def on_clock_jump(self, delta_s: float) -> None:
        """After the clock jumped by delta_s (s): nodes re-initialise what integrates over time."""

    def clock_s(self) -> float:
        """The node clock now (s): wall time, or /clock with use_sim_time."""
        return self.get_clock().now().nanoseconds * 1e-9

    def take(self, what: str) -> None:
        """Count a valid input message (its rate goes to /diagnostics)."""
        self.taken[what] = self.taken.get(what, 0) + 1

    def _start_diagnostics(self) -> None:
        """/diagnostics (diagnostic_msgs/DiagnosticArray, what diagnostic aggregators and rqt's
        robot monitor read) every DIAGNOSTICS_PERIOD_S of steady time, so it keeps coming when a
        simulated clock stops; hardware_id is the vehicle's namespace."""
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self._diag_last: tuple[float, dict[str, int], dict[str, int]] | None = None
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.diagnostics_timer = self.create_timer(DIAGNOSTICS_PERIOD_S, self.publish_diagnostics, clock=steady)

    def publish_diagnostics(self) -> None:
        now = time.monotonic()
        last_t, last_taken, last_dropped = self._diag_last or (now, {}, {})
        span = now - last_t
        values: dict[str, Any] = {}
        for what, n in sorted(self.taken.items()):
            values[f'{what} rate (Hz)'] = f'{(n - last_taken.get(what, 0)) / span:.1f}' if span > 0 else 'n/a'
        for what, n in sorted(self.dropped.items()):
            values[f'{what} dropped'] = n
        for topic, n in sorted(self.publish_failed.items()):
            values[f'publish refused on {topic}'] = n
        if self.managed:
            values['lifecycle'] = self.lifecycle_state()
        if self.configured:
            values.update(self.diagnostic_values())
        level, message = self.health() if self.active else (DiagnosticStatus.OK, self.lifecycle_state())
        fresh_drops = any(n > last_dropped.get(k, 0) for k, n in self.dropped.items())
        if level == DiagnosticStatus.OK and fresh_drops:
            level, message = DiagnosticStatus.WARN, 'malformed input dropped'
        conflicts = self.check_publishers()
        for topic, names in conflicts.items():
            values[f'publishers on {topic}'] = ', '.join(names)
        if conflicts:
            level = DiagnosticStatus.ERROR
            message = '; '.join(f'{len(n)} publishers on {t}' for t, n in conflicts.items())
        self._diag_last = (now, dict(self.taken), dict(self.dropped))
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        status = DiagnosticStatus(level=level, name=self.get_fully_qualified_name(), message=message)
        status.hardware_id = self.get_namespace()
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg.status = [status]
        self.publish_counted(self._diag_pub, msg)

    def check_publishers(self) -> dict[str, list[str]]:
        """Command topics with more than one publisher now (a rogue or a duplicated controller):
        topic -> the publishing nodes. Each new episode is logged once and counted; the
        messages stay validated one by one (docs/reliability.md, a second publisher)."""
        conflicts = {}
        for topic in self.single_publisher_topics:
            infos = self.get_publishers_info_by_topic(self.resolve_topic_name(topic))
            if len(infos) > 1:
                names = sorted(f'{i.node_namespace.rstrip("/")}/{i.node_name}' for i in infos)
                conflicts[topic] = names
                if topic not in self._conflicted:
                    self.publisher_conflicts[topic] = self.publisher_conflicts.get(topic, 0) + 1
                    self.get_logger().error(f'{len(infos)} publishers on {topic}: {", ".join(names)}')
        self._conflicted = set(conflicts)
        return conflicts

    def diagnostic_values(self) -> dict[str, Any]:
        """The node's own key/values on /diagnostics (nodes override); the loop timing if any."""
        if self.timing is None:
            return {}
        t = self.timing.report()
        return {'samples': t['samples'], 'samples missed': t['missed'], 'samples late': t['late']}

    def health(self) -> tuple[int, str]:
        """(DiagnosticStatus level, one-line message); WARN when the loop misses more than
        MISSED_WARN_SHARE of its samples. Nodes with more to say override and call this."""
        if self.timing is not None:
            t = self.timing.report()
            if (t['missed_share'] or 0.0) > MISSED_WARN_SHARE:
                return DiagnosticStatus.WARN, f'{t["missed"]} samples missed'
        return DiagnosticStatus.OK, 'ok'

    def new_instant(self, now: float, timer: Any = None) -> bool:
        """True once per clock reading: on simulated time a late timer can fire twice at one
        reading, and a second sample would integrate a controller twice on one measurement.
        Each sample taken is timed (self.timing: missed and late samples, jitter), against the
        grid of the sampling timer when there is one (quad_core.timing)."""
        if self._last_sample_t is not None and now <= self._last_sample_t:
            return False
        self._last_sample_t = now
        if self.timing is not None:
            if timer is not None and self.timing.grid_at is None:
                left_ns = timer.time_until_next_call()  # to its next call, which is on its grid
                if left_ns is not None:
                    self.timing.set_grid(now + left_ns * 1e-9)
            self.timing.sample(now)
        return True

    def drop(self, what: str, why: str = '') -> None:
        """Count (and log, at most every DROP_LOG_PERIOD_S per kind) a message that was not used:
        malformed, or why says. The throttle is kept here: rclpy's own costs about 0.2 ms a call,
        which a flood of bad messages turns into a starved node (docs/reliability.md)."""
        self.dropped[what] = self.dropped.get(what, 0) + 1
        now = time.monotonic()
        if now - self._drop_logged.get(what, -float('inf')) < DROP_LOG_PERIOD_S:
            return
        self._drop_logged[what] = now
        said = f'{why} dropped' if why else f'dropped malformed {what} message'
        self.get_logger().warning(f'{said} ({self.dropped[what]} so far)')

    def publish_counted(self, pub: Any, msg: Any) -> bool:
        """Publish msg on pub; a publish the middleware refuses (rclpy raises RCLError, e.g.
        Fast DDS giving up on the writer's lock after its max_blocking_time on a starved
        machine) is counted per topic, logged at most every DROP_LOG_PERIOD_S and shown on
        /diagnostics: one lost message, like a lost packet, never a node that dies
        (docs/reliability.md, publish refused)."""
        try:
            pub.publish(msg)
            return True
        except rclpy_implementation.RCLError as e:
            topic = pub.topic_name
            n = self.publish_failed[topic] = self.publish_failed.get(topic, 0) + 1
            now = time.monotonic()
            if now - self._publish_fail_logged.get(topic, -float('inf')) >= DROP_LOG_PERIOD_S:
                self._publish_fail_logged[topic] = now
                self.get_logger().error(f'publish on {topic} refused ({n} so far): {_one_line(e)}')
            return False

    def odom_max_age_s(self) -> float | None:
        """Odometry stamped older than this is dropped (nodes with an odometry timeout override)."""
        return None

    def admit(self, what: str, header: Any, frame: str | None, max_age_s: float | None) -> bool:
        """Whether a well-formed input may be used: in frame (None: any) and stamped neither older
        than max_age_s nor ahead of the node clock (interfaces.stamp_problem); otherwise it is
        dropped and counted as <what>_frame, <what>_stale or <what>_future (docs/reliability.md)."""
        return self.admit_stamped(what, header.frame_id, interfaces.stamp_to_sec(header.stamp), frame, max_age_s)

    def admit_stamped(self, what: str, frame_id: str, stamp: float, frame: str | None, max_age_s: float | None) -> bool:
        """admit() for a message read without its Python class (frame_id and stamp in s)."""
        if frame is not None and frame_id != frame:
            self.drop(f'{what}_frame', f'{what} in frame {frame_id!r}, not {frame!r}:')
            return False
        problem = interfaces.stamp_problem(stamp, self.clock_s(), max_age_s)
        if problem is not None:
            self.drop(f'{what}_{problem}', f'{what} stamped {stamp - self.clock_s():+.3f} s from now ({problem}):')
            return False
        return True

    def subscribe_odometry(self, on_new: Callable[[], None] | None = None, sync: bool = False) -> None:
        """Keep the newest valid odometry in self.meas (a one-row Measurement); on_new() after each.
        Odometry in another frame than world_frame (a parameter, REP 105's odom by default) is
        dropped and counted: no other participant can name the frame by speaking first."""
        self.odom_frame = declare(
            self, 'world_frame', interfaces.WORLD_FRAME, "the frame of odom's header (odometry in another is dropped)"
        )

        def on_odom(raw: bytes) -> None:
            # Read from the serialized bytes (odometry_cdr): at 1 kHz the message class costs more
            # than the control law. Frame and stamp first: a flood is mostly drops.
            fields = odometry_cdr.parse_odometry(raw)
            if fields is None:
                fields = interfaces.odometry_fields_of(raw)  # another encoding: the slow, general path
            if fields is None:
                self.drop('odom')
                return
            if not self.admit_stamped('odom', fields.frame_id, fields.stamp_s, self.odom_frame, self.odom_max_age_s()):
                return
            m = interfaces.measurement_of(fields.stamp_s, fields.pose, fields.twist)
            if m is None:
                self.drop('odom')
            else:
                self.take('odom')
                self.meas = m
                self.odom_rx = self.clock_s()
                if on_new is not None:
                    on_new()

        qos = interfaces.output_qos(interfaces.INPUT_QOS, sync)
        self.create_subscription(Odometry, interfaces.ODOM, on_odom, qos, raw=True)

    def declare_sync(self, period: float) -> bool:
        """The ``sync`` parameter: on synchronous simulated time the loop samples on each odometry
        stamped at one of its instants (multiples of its period) and then reports on sync/done."""
        sync = declare(
            self, 'sync', False, "synchronous simulated time: sample on odometry at this loop's instants, report done"
        )
        if sync:
            self.sync_period = period
            self.sync_pub = self.create_publisher(Header, interfaces.SYNC_DONE, interfaces.SYNC_QOS)
            # Armed when an instant waits for its output's readers; a steady clock, since on
            # simulated time no /clock comes until the instant is done.
            steady = Clock(clock_type=ClockType.STEADY_TIME)
            self.sync_wait_timer = self.create_timer(0.05, self._on_sync_wait, clock=steady)
            self.sync_wait_timer.cancel()
        return sync

    def _on_sync_wait(self) -> None:
        self.sync_wait_timer.cancel()
        self.on_sync_wait()

    def on_sync_wait(self) -> None:
        """A sync loop's instant waited for its readers: look again (loops override)."""

    def outputs_matched(self, *publishers: Any) -> bool:
        """Every output has wait_readers matched subscribers (checked until true once): a loop's
        first sample waits for them, so no listener misses the start of a flight."""
        if not getattr(self, '_outputs_matched', False):
            self._outputs_matched = all(p.get_subscription_count() >= self.wait_readers for p in publishers)
        return self._outputs_matched

    def declare_wait_readers(self) -> None:
        self.wait_readers = declare(
            self,
            'wait_readers',
            1,
            'matched subscribers each output needs before the first sample (so listeners miss nothing)',
            0,
            1000,
        )

    def is_instant(self, t: float, period: float) -> bool:
        """t is a multiple of period (to a microsecond: stamps are rounded to nanoseconds)."""
        k = round(t / period)
        return abs(k * period - t) < 1e-6

    def sync_done(self, t: float, published: int) -> None:
        self.publish_counted(self.sync_pub, interfaces.sync_done_to_cdr(t, self.get_name(), published))

    def close(self) -> None:
        """Called once after spinning stops, before destroy_node: flush counters and files."""
