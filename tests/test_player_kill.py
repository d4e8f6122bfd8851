"""The player SIGKILLed mid-flight and restarted (docs/reliability.md, node kill): a planner's
reference replayed from a bag into the position loop (reference:=topic). Killed, the position
loop holds the last reference position after reference_timeout_s (logged once, counted) and the
vehicle stays there; restarted where the flight is (start_offset_s), the vehicle follows the
replayed reference again."""

import time

import numpy as np
import pytest
from conftest import kill_node, restart_node
from rclpy.serialization import serialize_message

from quad_bag import report
from quad_bag.qos import profile_dict
from quad_bag.store import BagWriter, iter_decoded, read_bag
from quad_core.state import RefSample
from quad_lab.core.scenarios import get_scenario
from quad_msgs_util import interfaces
from quad_runner.graph import executable, fly

pytestmark = pytest.mark.graph

SPEED_M_S = 0.1  # along x, after HOVER_S of hover at (0, 0, 1)
HOVER_S = 2.0
RATE_HZ = 50.0
HOLD_M = 0.06  # the demo's odometry noise (six standard deviations: 0.03 m) and a little settling
TRACKING_M = 0.1  # the demo's PD cascade following a smooth reference under its noise and wind
# The demo's PD after its reference jumped 0.30 m ahead (measured: at most 0.22 m off 1-1.5 s
# later, 0.05 m after 2 s, 0.03 m after 3 s).
SETTLE_S = 3.0


def _reference(t: float) -> RefSample:
    moving = t > HOVER_S
    x = SPEED_M_S * (t - HOVER_S) if moving else 0.0
    return RefSample(t, np.array([x, 0.0, 1.0]), np.array([SPEED_M_S if moving else 0.0, 0.0, 0.0]), np.zeros(3))


def _planner_bag(folder, seconds: float) -> None:
    """A planner's /reference at RATE_HZ. Every message carries the stamp of now: the position loop
    takes a trajectory's first point whatever its stamp, and the flight's monitor drops stamps
    more than 30 s from its clock."""
    writer = BagWriter(folder)
    topic = '/' + interfaces.REFERENCE
    writer.add_topic(topic, 'trajectory_msgs/msg/MultiDOFJointTrajectory', [profile_dict(interfaces.STATE_QOS)])
    stamp, t0_ns = time.time(), time.time_ns()
    for k in range(int(seconds * RATE_HZ)):
        t = k / RATE_HZ
        ns = t0_ns + int(t * 1e9)
        writer.write(topic, serialize_message(interfaces.reference_to_msg(_reference(t), stamp)), ns, ns)
    writer.close()


def _rows(bag, topic: str, position) -> tuple[np.ndarray, np.ndarray]:
    rows = [(r.log_ns * 1e-9, position(m)) for r, m in iter_decoded(bag, report.find_topic(bag, topic))]
    return np.array([t for t, _ in rows]), np.array([p for _, p in rows])


def test_a_killed_player_holds_the_vehicle_and_its_restart_hands_the_reference_back(tmp_path):
    planner = tmp_path / 'planner'
    _planner_bag(planner, 40.0)
    # The position loop, the flight's monitor and the recorder subscribe to the reference.
    player = [executable('quad_bag', 'player'), '--ros-args', '-p', f'bag:={planner}']
    player += ['-p', 'wait_subscribers:=3']

    def where_the_planner_is(view):
        played_for = view.now() - view.monitor.snapshot()[interfaces.REFERENCE][0][0]  # since its first message
        return ['-p', f'start_offset_s:={played_for:.3f}']

    f = fly(
        get_scenario('demo'),
        'periodic',
        # The restart at 7 s; the player took 6.8 s from its restart to its first message here
        # idle (starting 4.7 s, then waiting for its three subscribers), more on a busy machine.
        24.0,
        workdir=tmp_path / 'run',
        record=tmp_path / 'bag',
        extra_params={'position_controller': {'reference': 'topic'}},
        companions=[('player', player)],
        actions=[(4.0, kill_node('player')), (7.0, restart_node('player', where_the_planner_is))],
    )
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    assert f.node_stats['plant']['crashed'] is None
    assert f.node_stats['position_controller']['failsafe']['reference_held'] == 1, f.node_stats
    (_, t_kill), (_, t_restart) = f.actions
    bag = read_bag(tmp_path / 'bag')
    ref_t, ref = _rows(bag, interfaces.REFERENCE, lambda m: m.points[0].transforms[0].translation.x)
    odom_t, odom = _rows(bag, interfaces.ODOM, lambda m: m.pose.pose.position.x)

    # Nothing from the killed player. For reference_timeout_s the loop still flies the last
    # point, its velocity too (at most SPEED_M_S * 1 s past it); then it holds that position.
    last = ref[ref_t < t_kill][-1]
    assert not np.any((ref_t > t_kill + 0.1) & (ref_t < t_restart))
    gap = odom[(odom_t > t_kill) & (odom_t < t_restart)]
    assert np.max(np.abs(gap - last)) < SPEED_M_S * 1.0 + HOLD_M, (last, gap.min(), gap.max())
    settled = odom[(odom_t > t_restart - 0.5) & (odom_t < t_restart)]
    assert settled.size > 20 and abs(np.median(settled) - last) < HOLD_M, (last, settled)

    # The restarted player resumes where the planner would be, and the vehicle follows it.
    resumed = ref_t > t_restart
    assert resumed.any(), 'the restarted player published nothing'
    assert ref[resumed][0] > last + 0.5 * SPEED_M_S * (t_restart - t_kill), (last, ref[resumed][0])
    # The resumed reference jumps ahead to where the planner is (SPEED_M_S times the gap); the
    # vehicle is judged once it had SETTLE_S to catch up, however long the restart took.
    late = odom_t > max(odom_t[-1] - 2.0, ref_t[resumed][0] + SETTLE_S)
    assert np.sum(late) > 50, f'the player resumed {ref_t[resumed][0] - t_restart:.1f} s after its restart'
    wanted = np.interp(odom_t[late], ref_t[resumed], ref[resumed])
    assert np.max(np.abs(odom[late] - wanted)) < TRACKING_M, np.max(np.abs(odom[late] - wanted))
