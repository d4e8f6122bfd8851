"""Managed nodes (docs/lifecycle.md): with lifecycle:=true each cascade node is built on configure,
samples only while active, and releases what it built on cleanup; an activate whose parameters
break a rule is refused with one line and leaves the node inactive. In-process transitions first
(no graph), then a graph brought up, flown, deactivated node by node and shut down by a client
that calls change_state as a lifecycle manager does."""

from __future__ import annotations

import subprocess
import time
from pathlib import Path

import pytest
from conftest import private_ros_context
from lifecycle_msgs.msg import Transition
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter

from quad_attitude_ctl.attitude_node import AttitudeNode
from quad_cascade.nodes import CASCADE
from quad_msgs_util import interfaces
from quad_runner.graph import GraphClient, Proc, domain_lease, executable, graph_env, stop, wait_exit

SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE
EVENT = {'lifecycle': True, 'mode': 'event', 'trigger': 'lowpass', 'lowpass.max_silence_s': 0.25}


@pytest.fixture
def context():
    with private_ros_context() as ctx:
        yield ctx


def _attitude(context, **params) -> AttitudeNode:
    overrides = [Parameter(k, value=v) for k, v in {**EVENT, **params}.items()]
    return AttitudeNode(context=context, parameter_overrides=overrides)


def _topics(node) -> set[str]:
    return {p.topic_name for p in node.publishers} | {s.topic_name for s in node.subscriptions}


def test_transitions_build_run_release_and_build_again(context, capfd):
    node = _attitude(context)
    try:
        assert node.lifecycle_state() == 'unconfigured' and '/control' not in _topics(node)
        assert node.trigger_configure() == SUCCESS
        assert node.lifecycle_state() == 'inactive' and {'/control', '/odom'} <= _topics(node)
        # Inactive, a value that breaks the heartbeat rule (1 s plant timeout) is taken ...
        assert node.set_parameters([Parameter('lowpass.max_silence_s', value=2.0)])[0].successful
        # ... and the activate that would fly it is refused, in one line, the node left inactive.
        assert node.trigger_activate() == FAILURE
        assert node.lifecycle_state() == 'inactive' and not node.active
        refused = [line for line in capfd.readouterr().err.splitlines() if 'activate refused' in line]
        assert len(refused) == 1 and 'not shorter than the plant command_timeout_s' in refused[0], refused
        # Both values of the rule set one by one, in an order whose middle is invalid: then it flies.
        node.set_parameters([Parameter('plant_command_timeout_s', value=3.0)])
        assert node.trigger_activate() == SUCCESS and node.active
        assert node.event_params.max_silence_s == 2.0 and node.plant_timeout == 3.0
        # Active, the rule holds at once, as for a plain node.
        assert not node.set_parameters([Parameter('lowpass.max_silence_s', value=5.0)])[0].successful
        assert node.trigger_deactivate() == SUCCESS and node.lifecycle_state() == 'inactive'
        assert node.trigger_cleanup() == SUCCESS
        assert node.lifecycle_state() == 'unconfigured' and '/control' not in _topics(node)
        # Configured again, it takes up the values it had.
        assert node.trigger_configure() == SUCCESS and node.event_params.max_silence_s == 2.0
        assert node.trigger_activate() == SUCCESS
        assert node.trigger_shutdown() == SUCCESS
        assert node.lifecycle_state() == 'finalized' and '/control' not in _topics(node)
    finally:
        node.destroy_node()


@pytest.mark.parametrize(
    'params,said',
    [
        ({'rate_hz': 0.0}, 'rate_hz'),
        ({'lowpass.max_silence_s': 1.5}, 'not shorter than the plant command_timeout_s'),
        ({'sync': True, 'use_sim_time': True}, 'not sync:=true'),
    ],
)
def test_a_configure_with_a_bad_parameter_fails_in_one_line_and_leaves_nothing(context, capfd, params, said):
    node = _attitude(context, **params)
    try:
        assert node.trigger_configure() == FAILURE
        assert node.lifecycle_state() == 'unconfigured' and '/control' not in _topics(node)
        failed = [line for line in capfd.readouterr().err.splitlines() if 'configure failed' in line]
        assert len(failed) == 1 and said in failed[0], failed
    finally:
        node.destroy_node()


def test_a_plain_node_is_active_from_its_constructor_and_has_no_lifecycle_services(context):
    node = AttitudeNode(context=context)
    try:
        assert node.lifecycle_state() == 'active' and '/control' in _topics(node)
        assert not any(s.srv_name.endswith('change_state') for s in node.services)
    finally:
        node.destroy_node()


# --- over the graph ---------------------------------------------------------------------------

WAIT_S = 300.0  # a guard against a hang only: each wait ends on what the nodes say
AT_GOAL_M = 0.15  # the demo's PD cascade under its odometry noise and wind, at rest at a waypoint


class VehicleStates:
    """The plant's vehicle_state, in the order it said them."""

    def __init__(self, client: GraphClient) -> None:
        from std_msgs.msg import String

        self.client, self.said = client, []
        client.node.create_subscription(
            String, interfaces.VEHICLE_STATE, lambda m: self.said.append(m.data), interfaces.VEHICLE_STATE_QOS
        )

    def wait_for(self, state: str, after: int = 0) -> list[str]:
        """Spin until state is said at or after index after; what was said from there on."""
        deadline = time.monotonic() + WAIT_S
        while state not in self.said[after:]:
            assert time.monotonic() < deadline, f'no {state!r} within {WAIT_S:g} s: {self.said}'
            self.client.spin_and(lambda: True)
        return self.said[after:]


def _start(params_file, dom, tmp_path) -> list[Proc]:
    procs = []
    for spec in CASCADE:
        log = tmp_path / f'{spec.name}.log'
        argv = [executable(spec.package, spec.executable), '--ros-args', '--params-file', str(params_file)]
        argv += ['-p', 'lifecycle:=true']
        with open(log, 'w') as fh:
            popen = subprocess.Popen(argv, env=graph_env(dom), stdout=fh, stderr=fh)
        procs.append(Proc(spec.name, popen, log))
    return procs


@pytest.mark.graph
def test_a_managed_cascade_flies_only_once_active_and_each_deactivation_engages_its_failsafe(tmp_path):
    from ament_index_python.packages import get_package_share_directory

    names = [spec.name for spec in CASCADE]
    shipped = Path(get_package_share_directory('quad_bringup')) / 'config' / 'demo_event.yaml'
    with domain_lease() as dom:
        procs = _start(shipped, dom, tmp_path)
        client = GraphClient(dom)
        try:
            states = VehicleStates(client)
            assert [client.lifecycle_state(n, WAIT_S) for n in names] == ['unconfigured'] * 3
            for n in names:
                assert client.change_state(n, Transition.TRANSITION_CONFIGURE, WAIT_S), n
            assert [client.lifecycle_state(n) for n in names] == ['inactive'] * 3
            # The plant says where it holds the vehicle, and nothing moves until all are active.
            assert states.wait_for(interfaces.HELD) == [interfaces.HELD]
            for n in names:
                assert client.change_state(n, Transition.TRANSITION_ACTIVATE, WAIT_S), n
            states.wait_for(interfaces.FLYING)
            # Deactivating the attitude loop stops the commands: the plant's fallback lands it.
            mark = len(states.said)
            assert client.change_state('attitude_controller', Transition.TRANSITION_DEACTIVATE, WAIT_S)
            assert states.wait_for(interfaces.LANDED, mark) == [interfaces.LEVELLING, interfaces.LANDED]
            mark = len(states.said)
            assert client.change_state('attitude_controller', Transition.TRANSITION_ACTIVATE, WAIT_S)
            states.wait_for(interfaces.FLYING, mark)
            # Deactivating the position loop stops the setpoints: the attitude loop's failsafe
            # descends and lands (the plant's fallback never engages: commands keep coming).
            mark = len(states.said)
            assert client.change_state('position_controller', Transition.TRANSITION_DEACTIVATE, WAIT_S)
            assert states.wait_for(interfaces.LANDED, mark) == [interfaces.LANDED]
            refused = client.call_trigger('position_controller/takeoff', WAIT_S)
            assert not refused.success and 'inactive' in refused.message
            for n in reversed(names):
                if client.lifecycle_state(n) == 'active':
                    assert client.change_state(n, Transition.TRANSITION_DEACTIVATE, WAIT_S), n
                assert client.change_state(n, Transition.TRANSITION_INACTIVE_SHUTDOWN, WAIT_S), n
            # Shut down, each process exits by itself, with 0.
            assert [wait_exit(p, WAIT_S) for p in procs] == [0, 0, 0], [p.log_tail() for p in procs]
        finally:
            client.close()
            stop(procs)
    attitude_log = (tmp_path / 'attitude_controller.log').read_text()
    assert 'failsafe: descend' in attitude_log, attitude_log[-2000:]


@pytest.mark.graph
def test_the_stack_example_brings_the_cascade_up_flies_the_planners_path_and_shuts_it_down(tmp_path):
    """The nodes stack_example.launch.py starts (expanded as ros2 launch would, tests/launchstub.py),
    started as launch_ros starts them: the stand-in manager brings the managed cascade up, the
    stand-in planner's path is flown to its last waypoint, and the manager's ~/shutdown ends the
    cascade's processes, each with 0."""
    import numpy as np
    from ament_index_python.packages import get_package_share_directory
    from launchstub import expand, start
    from nav_msgs.msg import Odometry
    from std_msgs.msg import String

    from quad_cascade.settings import DEFAULT_WAYPOINTS

    launch = Path(get_package_share_directory('quad_bringup')) / 'launch' / 'stack_example.launch.py'
    nodes = expand(launch)
    goal = np.array(DEFAULT_WAYPOINTS[-3:])
    with domain_lease() as dom:
        env = graph_env(dom)
        procs = [Proc(n.name, start(n, env, tmp_path, executable), tmp_path / f'{n.name}.log') for n in nodes]
        client = GraphClient(dom)
        try:
            managed, here = [], []
            latched = interfaces.VEHICLE_STATE_QOS  # as the manager publishes ~/managed_state
            client.node.create_subscription(
                String, 'lifecycle_manager/managed_state', lambda m: managed.append(m.data), latched
            )
            client.node.create_subscription(
                Odometry, interfaces.ODOM, lambda m: here.append(m.pose.pose.position), interfaces.MONITOR_QOS
            )

            def at_goal() -> bool:
                p = here[-1] if here else None
                return p is not None and np.linalg.norm([p.x - goal[0], p.y - goal[1], p.z - goal[2]]) < AT_GOAL_M

            deadline = time.monotonic() + WAIT_S
            while not ('active' in managed and at_goal()):
                failed = time.monotonic() > deadline or any(m.startswith('failed') for m in managed)
                assert not failed, (managed, here[-1:], [p.log_tail() for p in procs])
                client.spin_and(lambda: True)
            names = [s.name for s in CASCADE]
            for service, said, state in (('pause', 'paused', 'inactive'), ('resume', 'active', 'active')):
                response = client.call_trigger(f'lifecycle_manager/{service}', WAIT_S)
                assert response.success and response.message == said, response
                assert [client.lifecycle_state(n) for n in names] == [state] * 3, service
            response = client.call_trigger('lifecycle_manager/shutdown', WAIT_S)
            assert response.success and response.message == 'shut down', response
            cascade = [p for p in procs if p.name in {s.name for s in CASCADE}]
            assert [wait_exit(p, WAIT_S) for p in cascade] == [0, 0, 0], [p.log_tail() for p in cascade]
        finally:
            client.close()
            codes = stop(procs)
    assert codes['lifecycle_manager'] == 0 and codes['example_planner'] == 0, codes
    assert 'path of 3 waypoints sent' in (tmp_path / 'example_planner.log').read_text()
