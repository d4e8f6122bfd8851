"""Bare rclpy ping-pong between two processes: the transport floor under the control loop.

    ./quad python bench/pingpong.py            # starts its own pong process, prints JSON

Ping publishes a stamped message at --rate Hz (RELIABLE, depth 1, like `control`); pong
republishes it at once; ping records each round trip.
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
    from quad_bringup.graph import graph_env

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
    deadline = time.monotonic() + 30
    while node.count_subscribers('ping') == 0 or node.count_publishers('pong') == 0:
        ex.spin_once(timeout_sec=0.05)
        if time.monotonic() > deadline:
            raise SystemExit('pong did not come up')
    time.sleep(0.5)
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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--role', choices=['ping', 'pong'], default='ping')
    ap.add_argument('--domain', type=int, default=None)
    ap.add_argument('--rate', type=float, default=100.0)
    ap.add_argument('--seconds', type=float, default=10.0)
    a = ap.parse_args()
    if a.role == 'pong':
        pong(a.domain)
        return
    import os

    from quad_bringup.graph import domain_lease

    with domain_lease(a.domain) as dom:
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        print(json.dumps(ping(dom, a.rate, a.seconds)))


if __name__ == '__main__':
    main()
