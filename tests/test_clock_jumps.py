"""Simulated time jumping (docs/reliability.md, time): /clock leaps forward and then back (what a
plant restarted on simulated time does). The attitude loop logs each jump once, re-initialises
its controller, keeps sampling on the new clock, and never sends a NaN; odometry stamped on
another clock is dropped and counted."""

import math
import re
import time

from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from test_graph_options import _attitude_inputs, _framed, _hovering, _publish_and_stop

from quad_msgs_util import interfaces


def _stamped_at(msg, t):
    interfaces.sec_to_stamp(t, msg.header.stamp)
    return msg


def test_the_attitude_loop_rides_out_clock_jumps_both_ways(tmp_path):
    sent_in = {}
    got = []

    def publish(node, proc):
        node.create_subscription(WrenchStamped, interfaces.CONTROL, got.append, interfaces.MONITOR_QOS)
        clock_pub = node.create_publisher(Clock, '/clock', 10)
        odom_pub, sp_pub, executor = _attitude_inputs(node, proc)
        t = 10.0
        for label, jump_to, steps in (('before', None, 150), ('forward', 40.0, 150), ('back', 5.0, 150)):
            if jump_to is not None:
                t = jump_to
            # Odometry stamped on another clock (here the wall clock): far ahead of simulated time.
            stale = _framed(Odometry(), node, interfaces.WORLD_FRAME)
            for _ in range(steps):
                t += 0.005
                c = Clock()
                interfaces.sec_to_stamp(t, c.clock)
                clock_pub.publish(c)
                m = _hovering(Odometry())
                m.header.frame_id = interfaces.WORLD_FRAME
                odom_pub.publish(_stamped_at(m, t))
                sp = JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[0.05, 0.0, 0.0, 15.7])
                sp.header.frame_id = interfaces.BODY_FRAME
                sp_pub.publish(_stamped_at(sp, t))
                executor.spin_once(timeout_sec=0.0)
                time.sleep(0.005)
            odom_pub.publish(stale)
            for _ in range(10):
                executor.spin_once(timeout_sec=0.01)
            sent_in[label] = len(got)

    stats, out = _publish_and_stop(
        'quad_attitude_ctl', 'attitude_controller', tmp_path / 's.json', publish, 'use_sim_time:=true', 'controller:=pd'
    )
    jumps = re.findall(r'clock jumped ([+-][0-9.]+) s', out)
    # Forward from about 10.75 s to 40, back from about 40.75 s to 5 (as the loop last read its clock).
    assert len(jumps) == 2 and 27 < float(jumps[0]) < 31 and -37 < float(jumps[1]) < -34, out[-3000:]
    # It kept sampling and sending after each jump.
    assert 0 < sent_in['before'] < sent_in['forward'] < sent_in['back'], sent_in
    assert all(math.isfinite(v) for c in got for v in (c.wrench.force.z, c.wrench.torque.x, c.wrench.torque.y))
    assert stats.get('dropped_odom_future', 0) >= 3, stats
    assert 'Traceback' not in out
