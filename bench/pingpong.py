"""Bare rclpy ping-pong between two processes: the transport floor under the control loop.

    ./quad python bench/pingpong.py            # starts its own pong process, prints JSON

Paced (default): ping publishes a stamped WrenchStamped at --rate Hz (RELIABLE, depth 1, like
`control`); pong republishes it at once; ping records each round trip, which includes each
side's wake-up from sleep.

Back to back (--back-to-back): the synchronous-time pattern without any simulation: ping sends
an Odometry (as the plant sends odometry), pong answers with a WrenchStamped (as the attitude
loop answers with a command) stamped with its receive time, and ping sends the next Odometry
from the callback that receives the answer. Both sides spin the executor the nodes use
(quad_node_framework.node_support.make_executor), with the nodes' QoS. The round trip is then the
floor of one synchronous instant; the one-way time is pong's receive stamp minus ping's send.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

import numpy as np
import rclpy
from geometry_msgs.msg import WrenchStamped
from rclpy.executors import SingleThreadedExecutor

sys.path.insert(0, __import__('os').path.dirname(__file__))


def qos():
    from quad_msgs_util.interfaces import COMMAND_QOS

    return COMMAND_QOS


def _wait_for_pong(node, ex) -> None:
    """Until the pong process listens on ping and answers on pong (30 s at most)."""
    deadline = time.monotonic() + 30
    while node.count_subscribers('ping') == 0 or node.count_publishers('pong') == 0:
        ex.spin_once(timeout_sec=0.05)
        if time.monotonic() > deadline:
            raise SystemExit('pong did not come up')
    time.sleep(0.5)


def pong(domain: int) -> None:
    rclpy.init(domain_id=domain)
    node = rclpy.create_node('pong')
    pub = node.create_publisher(WrenchStamped, 'pong', qos())
    node.create_subscription(WrenchStamped, 'ping', pub.publish, qos())
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def ping(domain: int, rate: float, seconds: float) -> dict:
    from quad_runner.graph import graph_env

    env = graph_env(domain)
    child = subprocess.Popen([sys.executable, __file__, '--role', 'pong', '--domain', str(domain)], env=env)
    rclpy.init(domain_id=domain)
    node = rclpy.create_node('ping')
    pub = node.create_publisher(WrenchStamped, 'ping', qos())
    rtts: list[float] = []
    sent: dict[int, float] = {}

    def on_pong(msg: WrenchStamped) -> None:
        t0 = sent.pop(msg.header.stamp.nanosec, None)
        if t0 is not None:
            rtts.append(time.perf_counter() - t0)

    node.create_subscription(WrenchStamped, 'pong', on_pong, qos())
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    _wait_for_pong(node, ex)
    seq = 0
    period = 1.0 / rate
    next_t = time.monotonic()
    end = next_t + seconds
    while time.monotonic() < end:
        now = time.monotonic()
        if now >= next_t:
            msg = WrenchStamped()
            msg.header.stamp.nanosec = seq
            sent[seq] = time.perf_counter()
            pub.publish(msg)
            seq += 1
            next_t += period
        ex.spin_once(timeout_sec=max(0.0, min(next_t - time.monotonic(), 0.01)))
    child.send_signal(2)
    child.wait(timeout=10)
    node.destroy_node()
    rclpy.try_shutdown()
    r = np.array(rtts)
    return {
        'sent': seq,
        'received': int(len(r)),
        'rtt_p50_s': float(np.percentile(r, 50)),
        'rtt_p99_s': float(np.percentile(r, 99)),
        'one_way_p50_s': float(np.percentile(r, 50) / 2),
        'one_way_p99_s': float(np.percentile(r, 99) / 2),
    }


def pong_back_to_back(domain: int) -> None:
    from nav_msgs.msg import Odometry

    from quad_msgs_util.interfaces import COMMAND_PUB_QOS, STATE_QOS
    from quad_node_framework.node_support import make_executor

    rclpy.init(domain_id=domain)
    node = rclpy.create_node('pong')
    pub = node.create_publisher(WrenchStamped, 'pong', COMMAND_PUB_QOS)

    def on_ping(msg: Odometry) -> None:
        now = time.time_ns()
        reply = WrenchStamped()
        reply.header.stamp.sec, reply.header.stamp.nanosec = divmod(now, 1_000_000_000)
        reply.wrench.force.z = msg.pose.pose.position.x  # the sequence number, echoed
        if rclpy.ok():  # not once SIGINT has shut the context down
            pub.publish(reply)

    node.create_subscription(Odometry, 'ping', on_ping, STATE_QOS)
    ex = make_executor()
    ex.add_node(node)
    try:
        while rclpy.ok():
            ex.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def ping_back_to_back(domain: int, seconds: float) -> dict:
    from nav_msgs.msg import Odometry

    from quad_msgs_util.interfaces import COMMAND_QOS, STATE_QOS
    from quad_node_framework.node_support import make_executor
    from quad_runner.graph import graph_env

    env = graph_env(domain)
    cmd = [sys.executable, __file__, '--role', 'pong', '--back-to-back', '--domain', str(domain)]
    child = subprocess.Popen(cmd, env=env)
    rclpy.init(domain_id=domain)
    node = rclpy.create_node('ping')
    pub = node.create_publisher(Odometry, 'ping', STATE_QOS)
    rtts: list[float] = []
    one_way: list[float] = []
    state = {'seq': 0, 'sent_ns': 0, 'sent_perf': 0.0, 'running': False}

    def send() -> None:
        msg = Odometry()
        msg.pose.pose.position.x = float(state['seq'])
        msg.pose.pose.orientation.w = 1.0
        state['sent_perf'] = time.perf_counter()
        state['sent_ns'] = time.time_ns()
        pub.publish(msg)

    def on_pong(msg: WrenchStamped) -> None:
        if not state['running'] or int(msg.wrench.force.z) != state['seq']:
            return
        rtts.append(time.perf_counter() - state['sent_perf'])
        received_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        one_way.append((received_ns - state['sent_ns']) * 1e-9)
        state['seq'] += 1
        send()

    node.create_subscription(WrenchStamped, 'pong', on_pong, COMMAND_QOS)
    ex = make_executor()
    ex.add_node(node)
    _wait_for_pong(node, ex)
    state['running'] = True
    start = time.perf_counter()
    end = time.monotonic() + seconds
    send()
    while time.monotonic() < end:
        ex.spin_once(timeout_sec=0.05)
    state['running'] = False
    elapsed = time.perf_counter() - start
    child.send_signal(2)
    child.wait(timeout=10)
    node.destroy_node()
    rclpy.try_shutdown()
    r, w = np.array(rtts), np.array(one_way)
    return {
        'mode': 'back_to_back',
        'round_trips': int(len(r)),
        'round_trips_per_s': len(r) / elapsed,
        'rtt_mean_s': float(elapsed / max(len(r), 1)),
        'rtt_p50_s': float(np.percentile(r, 50)),
        'rtt_p99_s': float(np.percentile(r, 99)),
        'one_way_p50_s': float(np.percentile(w, 50)),
        'one_way_p99_s': float(np.percentile(w, 99)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--role', choices=['ping', 'pong'], default='ping')
    ap.add_argument('--domain', type=int, default=None)
    ap.add_argument('--rate', type=float, default=100.0)
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--back-to-back', action='store_true', help='next ping from the pong callback, no pacing')
    a = ap.parse_args()
    if a.role == 'pong':
        (pong_back_to_back if a.back_to_back else pong)(a.domain)
        return
    import os

    from quad_runner.graph import domain_lease

    with domain_lease(a.domain) as dom:
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        result = ping_back_to_back(dom, a.seconds) if a.back_to_back else ping(dom, a.rate, a.seconds)
        print(json.dumps(result))


if __name__ == '__main__':
    main()
