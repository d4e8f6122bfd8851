"""Graph options and bad input on the wire: simulated time with /clock, a namespace that moves
the whole vehicle, malformed messages dropped and counted (never integrated)."""

import json
import math
import signal
import subprocess
import time

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from quad_core.state import RefSample
from quad_lab.core.scenarios import get_scenario
from quad_msgs_util import interfaces
from quad_runner.graph import domain_lease, executable, fly, graph_env

pytestmark = pytest.mark.graph


def test_simulated_time_runs_at_the_requested_real_time_factor(tmp_path):
    f = fly(get_scenario('demo'), 'event', 4.0, workdir=tmp_path, rtf=0.5)
    r = f.report
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    assert r['rtf'] == pytest.approx(0.5, abs=0.05)
    # 4 simulated seconds of 100 Hz odometry, counted by the monitor (not the window it was given).
    assert r['topics']['odom']['count'] == pytest.approx(400, rel=0.1)
    assert r['timings']['connected_s'] > 0
    assert r['tracking']['rms_m'] < 0.05


def test_a_namespace_moves_the_whole_vehicle(tmp_path):
    f = fly(get_scenario('demo'), 'periodic', 4.0, workdir=tmp_path, namespace='/uav7')
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    assert f.report['topics']['control']['count'] > 300
    assert f.report['tracking']['rms_m'] < 0.05
    assert 'uav7.plant' in (tmp_path / 'plant.log').read_text()


def test_one_process_hosts_the_three_nodes_under_a_namespace(tmp_path):
    # Composition: one process, one executor, the same node names, topics and counters.
    f = fly(get_scenario('demo'), 'periodic', 4.0, workdir=tmp_path, namespace='/uav8', one_process=True)
    assert f.exit_codes == {'vehicle': 0}
    assert set(f.node_stats) == {'plant', 'attitude_controller', 'position_controller'}
    assert all(f.node_stats.values()), f.node_stats  # every node wrote its counters on exit
    sent = f.node_stats['attitude_controller']['sent']
    assert f.report['topics']['control']['count'] > 300 and sent >= f.report['topics']['control']['count']
    assert f.report['tracking']['rms_m'] < 0.05
    log = (tmp_path / 'vehicle.log').read_text()
    assert all(f'uav8.{n}' in log for n in ('plant', 'attitude_controller', 'position_controller')), log


def test_a_bad_parameter_of_a_composed_node_names_the_node(tmp_path):
    with domain_lease() as dom:
        out = subprocess.run(
            [executable('quad_cascade', 'vehicle'), '--ros-args', '-p', 'plant:physics_dt:=-5.0'],
            env=graph_env(dom),
            capture_output=True,
            text=True,
            timeout=60,
        )
    assert out.returncode == 2, out
    assert 'plant' in out.stderr.strip().splitlines()[-1] and 'Traceback' not in out.stderr


def _publish_and_stop(exe_pkg, exe, stats, publish, *params: str):
    with domain_lease() as dom:
        extra = [a for p in params for a in ('-p', p)]
        proc = subprocess.Popen(
            [executable(exe_pkg, exe), '--ros-args', '-p', f'stats_path:={stats}', *extra],
            env=graph_env(dom),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=dom)
        node = rclpy.create_node('bad_input_source', context=ctx)
        try:
            publish(node, proc)
        finally:
            proc.send_signal(signal.SIGINT)
            out, _ = proc.communicate(timeout=15)
            node.destroy_node()
            rclpy.try_shutdown(context=ctx)
    assert proc.returncode == 0, out
    return json.loads(stats.read_text()), out


def _wait_matched(pub, proc, timeout=20.0):
    deadline = time.monotonic() + timeout
    while pub.get_subscription_count() == 0:
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.05)
    time.sleep(0.3)


def _acked(pub) -> None:
    # Depth-1 topics keep only the newest sample: the next one is published once this one was
    # acknowledged, so a busy receiver cannot lose one (the counts below are exact).
    from rclpy.duration import Duration

    assert pub.wait_for_all_acked(Duration(seconds=10))


def _framed(msg, node, frame):
    """Stamped now in frame: well-formed but for its values (frames and stamps: test_input_storms)."""
    msg.header.frame_id = frame
    msg.header.stamp = node.get_clock().now().to_msg()
    return msg


def _attitude_inputs(node, proc):
    """Odometry and setpoint publishers into one attitude node, both matched, and an executor
    spinning node (for what the test listens to)."""
    from rclpy.executors import SingleThreadedExecutor

    odom_pub = node.create_publisher(Odometry, interfaces.ODOM, interfaces.STATE_QOS)
    sp_pub = node.create_publisher(JointState, interfaces.ATTITUDE_SETPOINT, interfaces.COMMAND_QOS)
    _wait_matched(odom_pub, proc)
    _wait_matched(sp_pub, proc)
    executor = SingleThreadedExecutor(context=node.context)
    executor.add_node(node)
    return odom_pub, sp_pub, executor


def _hovering(msg):
    """msg (Odometry) at 1 m, level and at rest."""
    msg.pose.pose.position.z = 1.0
    msg.pose.pose.orientation.w = 1.0
    return msg


def test_attitude_node_drops_and_counts_malformed_odometry_and_setpoints(tmp_path):
    def publish(node, proc):
        odom_pub = node.create_publisher(Odometry, interfaces.ODOM, interfaces.STATE_QOS)
        sp_pub = node.create_publisher(JointState, interfaces.ATTITUDE_SETPOINT, interfaces.COMMAND_QOS)
        _wait_matched(odom_pub, proc)
        _wait_matched(sp_pub, proc)
        for bad in range(3):
            m = Odometry()
            m.pose.pose.orientation.w = 1.0
            m.pose.pose.position.x = math.nan if bad == 0 else 0.0
            m.twist.twist.angular.y = math.inf if bad == 1 else 0.0
            if bad == 2:
                m.pose.pose.orientation.w = 0.5  # not a unit quaternion
            odom_pub.publish(_framed(m, node, interfaces.WORLD_FRAME))
            _acked(odom_pub)
        sp = JointState(name=['roll', 'pitch'], position=[0.0, 0.0])
        sp_pub.publish(_framed(sp, node, interfaces.BODY_FRAME))
        _acked(sp_pub)
        sp = JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[0.0, math.nan, 0.0, 15.0])
        sp_pub.publish(_framed(sp, node, interfaces.BODY_FRAME))
        _acked(sp_pub)
        time.sleep(0.5)

    stats, out = _publish_and_stop('quad_attitude_ctl', 'attitude_controller', tmp_path / 's.json', publish)
    assert stats['dropped_odom'] == 3 and stats['dropped_setpoint'] == 2, stats
    assert stats['sent'] == 0  # nothing valid arrived: nothing computed, nothing sent
    assert 'Traceback' not in out


def test_position_node_drops_and_counts_malformed_odometry_and_references(tmp_path):
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    def publish(node, proc):
        odom_pub = node.create_publisher(Odometry, interfaces.ODOM, interfaces.STATE_QOS)
        ref_pub = node.create_publisher(MultiDOFJointTrajectory, interfaces.REFERENCE, interfaces.STATE_QOS)
        _wait_matched(odom_pub, proc)
        _wait_matched(ref_pub, proc)
        for bad in range(2):
            m = Odometry()
            m.pose.pose.orientation.w = 1.0 if bad == 0 else 2.0  # NaN velocity; not a unit quaternion
            m.twist.twist.linear.z = math.nan if bad == 0 else 0.0
            odom_pub.publish(_framed(m, node, interfaces.WORLD_FRAME))
            _acked(odom_pub)
        ref_pub.publish(_framed(MultiDOFJointTrajectory(), node, interfaces.WORLD_FRAME))  # no points
        _acked(ref_pub)
        nan_point = interfaces.reference_to_msg(
            RefSample(0.0, np.array([0.0, math.nan, 1.0]), np.zeros(3), np.zeros(3)), 0.0
        )
        ref_pub.publish(nan_point)
        _acked(ref_pub)
        time.sleep(0.5)

    stats, out = _publish_and_stop(
        'quad_position_ctl', 'position_controller', tmp_path / 'pos.json', publish, 'reference:=topic'
    )
    assert stats['dropped'] == {'odom': 2, 'reference': 2}, stats
    assert stats['published'] == 0  # no valid odometry: no sample, no setpoint
    assert 'Traceback' not in out


def test_plant_drops_malformed_commands_and_stays_held(tmp_path):
    def publish(node, proc):
        pub = node.create_publisher(WrenchStamped, interfaces.CONTROL, interfaces.COMMAND_QOS)
        _wait_matched(pub, proc)
        for value in (math.nan, -5.0, math.inf):
            m = WrenchStamped()
            m.wrench.force.z = value
            pub.publish(_framed(m, node, interfaces.BODY_FRAME))
            _acked(pub)
        time.sleep(0.3)

    stats, _out = _publish_and_stop('quad_plant', 'plant', tmp_path / 'p.json', publish)
    assert stats['control_dropped'] == 3 and stats['control_received'] == 0, stats
    assert stats['sim_time_s'] == 0.0  # never started integrating


def test_rotor_output_sends_each_command_through_the_mixer_as_rotor_thrusts(tmp_path):
    """rotor_output:=true: every control command also goes out as per-rotor thrusts (JointState
    efforts rotor_0..rotor_3) whose wrench, through the vehicle's allocation, is the command."""
    from geometry_msgs.msg import WrenchStamped

    from quad_core.mixer import Mixer
    from quad_core.vehicles import PAPER002

    got = {'control': [], 'rotors': []}

    def publish(node, proc):
        # Reliable and deep: a loaded machine must not make this listener lose a message.
        node.create_subscription(WrenchStamped, interfaces.CONTROL, got['control'].append, interfaces.MONITOR_QOS)
        node.create_subscription(JointState, 'rotor_thrusts', got['rotors'].append, interfaces.MONITOR_QOS)
        odom_pub, sp_pub, executor = _attitude_inputs(node, proc)
        for k in range(40):
            odom_pub.publish(_framed(_hovering(Odometry()), node, interfaces.WORLD_FRAME))
            roll = 0.05 * (k % 5)
            sp = JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[roll, 0.0, 0.0, 15.0])
            sp_pub.publish(_framed(sp, node, interfaces.BODY_FRAME))
            executor.spin_once(timeout_sec=0.02)
        for _ in range(20):
            executor.spin_once(timeout_sec=0.05)

    stats, _ = _publish_and_stop(
        'quad_attitude_ctl', 'attitude_controller', tmp_path / 's.json', publish, 'controller:=pd', 'rotor_output:=true'
    )

    def stamp(m):
        return m.header.stamp.sec, m.header.stamp.nanosec

    rotors = {stamp(r): r for r in got['rotors']}
    # The node keeps sending until it is stopped, and this listener takes one message per spin:
    # commands after the last rotor message it took may have theirs still queued. Every command
    # up to that one has its rotors.
    last = max(rotors, default=(0, 0))
    taken = [c for c in got['control'] if stamp(c) <= last]
    pairs = [(c, rotors[stamp(c)]) for c in taken if stamp(c) in rotors]
    assert stats['sent'] > 10 and len(pairs) == len(taken) > 10, (stats, len(pairs), len(taken))
    mixer = Mixer([PAPER002])
    for c, r in pairs:
        assert list(r.name) == ['rotor_0', 'rotor_1', 'rotor_2', 'rotor_3']
        w = mixer.wrench(np.array([r.effort]))[0]
        assert w[0] == pytest.approx(c.wrench.force.z, abs=1e-9)
        assert w[1:] == pytest.approx([c.wrench.torque.x, c.wrench.torque.y, c.wrench.torque.z], abs=1e-9)


def test_position_node_holds_the_last_position_of_a_planner_that_went_quiet(tmp_path):
    """reference:=topic: a planner's stream stops; after reference_timeout_s the node holds the
    last reference position (zero velocity and acceleration), says so once, and counts it."""
    from rclpy.executors import SingleThreadedExecutor
    from trajectory_msgs.msg import MultiDOFJointTrajectory

    setpoints = []

    def publish(node, proc):
        odom_pub = node.create_publisher(Odometry, interfaces.ODOM, interfaces.STATE_QOS)
        ref_pub = node.create_publisher(MultiDOFJointTrajectory, interfaces.REFERENCE, interfaces.STATE_QOS)
        node.create_subscription(JointState, interfaces.ATTITUDE_SETPOINT, setpoints.append, 10)
        _wait_matched(odom_pub, proc)
        _wait_matched(ref_pub, proc)
        executor = SingleThreadedExecutor(context=node.context)
        executor.add_node(node)
        t0 = time.monotonic()
        while time.monotonic() - t0 < 3.0:  # odometry throughout; the reference for the first second
            m = Odometry()
            m.header.frame_id = 'odom'
            m.header.stamp = node.get_clock().now().to_msg()
            m.pose.pose.position.z = 1.0
            m.pose.pose.orientation.w = 1.0
            odom_pub.publish(m)
            if time.monotonic() - t0 < 1.0:
                moving = RefSample(0.0, np.array([0.5, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]), np.zeros(3))
                ref_pub.publish(interfaces.reference_to_msg(moving, 0.0))
            executor.spin_once(timeout_sec=0.02)

    stats, out = _publish_and_stop(
        'quad_position_ctl',
        'position_controller',
        tmp_path / 'pos.json',
        publish,
        'reference:=topic',
        'controller:=pd',
        'reference_timeout_s:=0.5',
        'wait_readers:=1',
    )
    assert stats['failsafe']['reference_held'] == 1, stats
    assert out.count('reference lost: holding its last position') == 1, out
    assert len(setpoints) > 50


def test_setpoints_beyond_the_envelope_are_clamped_and_counted(tmp_path):
    """A planner (or a rogue) asks for 80 degrees of roll and thirty times the hover thrust: the
    attitude loop flies 1 rad (envelope.max_tilt_rad) and the rotors' sum, and counts it."""
    from geometry_msgs.msg import WrenchStamped

    from quad_core.vehicles import PAPER002

    got = []

    def publish(node, proc):
        node.create_subscription(WrenchStamped, interfaces.CONTROL, got.append, interfaces.MONITOR_QOS)
        odom_pub, sp_pub, executor = _attitude_inputs(node, proc)
        for _ in range(30):
            odom_pub.publish(_framed(_hovering(Odometry()), node, interfaces.WORLD_FRAME))
            sp = JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[1.4, 0.0, 0.0, 30 * 15.7])
            sp_pub.publish(_framed(sp, node, interfaces.BODY_FRAME))
            executor.spin_once(timeout_sec=0.02)
        for _ in range(10):
            executor.spin_once(timeout_sec=0.05)

    stats, _ = _publish_and_stop(
        'quad_attitude_ctl', 'attitude_controller', tmp_path / 's.json', publish, 'controller:=pd'
    )
    assert stats['samples'] > 10 and stats['clamped'] == stats['samples'], stats
    assert got and all(c.wrench.force.z <= 4 * PAPER002.rotor_max / (np.cos(1.0) * 0.999) for c in got)
