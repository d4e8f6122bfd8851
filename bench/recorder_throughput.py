"""Recorder throughput: the aggregate message rate it records with no loss, and its CPU share.

    ./quad python bench/recorder_throughput.py [--rates 1000,3000,5000] [--seconds 10]

For each aggregate rate, two publisher processes share the load over four topics
(geometry_msgs/WrenchStamped, RELIABLE, keep-last 100 on the publisher), the recorder records
for --seconds, and the bag is counted against what was published. CPU is the recorder's user +
system time over the recording, in % of one core.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

TOPICS = ['/bench/a', '/bench/b', '/bench/c', '/bench/d']


def publisher(domain: int, topics: list[str], rate: float, seconds: float, ready: str) -> None:
    import rclpy
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

    rclpy.init(domain_id=domain)
    node = rclpy.create_node(f'bench_pub_{os.getpid()}')
    qos = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST, depth=100)
    pubs = [node.create_publisher(WrenchStamped, t, qos) for t in topics]
    while not all(p.get_subscription_count() > 0 for p in pubs):
        time.sleep(0.02)
    Path(ready).touch()
    while not Path(ready + '.go').exists():
        time.sleep(0.005)
    msg = WrenchStamped()
    sent = 0
    t0 = time.monotonic()
    per_topic = rate / len(pubs)
    while True:
        now = time.monotonic() - t0
        if now >= seconds:
            break
        due = int(now * per_topic) + 1
        while sent < due * len(pubs):
            msg.wrench.force.z = float(sent)
            pubs[sent % len(pubs)].publish(msg)
            sent += 1
        time.sleep(0.002)
    print(json.dumps({'sent': sent}))
    node.destroy_node()
    rclpy.try_shutdown()


def cpu_seconds(pid: int) -> float:
    fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def run(rate: float, seconds: float) -> dict:
    from quad_bag.store import read_bag
    from quad_runner.graph import domain_lease, executable, graph_env

    work = Path(tempfile.mkdtemp(prefix='quad-rec-bench-'))
    with domain_lease() as dom:
        env = graph_env(dom)
        prefix = os.environ.get('QUAD_BENCH_RECORDER_PREFIX', '').split()
        rec = subprocess.Popen(
            prefix
            + [
                executable('quad_bag', 'recorder'),
                '--ros-args',
                '-p',
                f'output:={work / "bag"}',
                '-p',
                f'topics:={json.dumps(TOPICS)}',
                '-p',
                'types:=' + json.dumps(['geometry_msgs/msg/WrenchStamped'] * len(TOPICS)),
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.STDOUT,
        )
        pubs = []
        for k, topics in enumerate((TOPICS[:2], TOPICS[2:])):
            ready = str(work / f'ready{k}')
            pubs.append(
                (
                    ready,
                    subprocess.Popen(
                        [
                            sys.executable,
                            __file__,
                            '--publisher',
                            '--domain',
                            str(dom),
                            '--topics',
                            ','.join(topics),
                            '--rate',
                            str(rate / 2),
                            '--seconds',
                            str(seconds),
                            '--ready',
                            ready,
                        ],
                        env=env,
                        stdout=subprocess.PIPE,
                        text=True,
                    ),
                )
            )
        while not all(Path(r).exists() for r, _ in pubs):
            time.sleep(0.02)
        c0, w0 = cpu_seconds(rec.pid), time.monotonic()
        for r, _ in pubs:
            Path(r + '.go').touch()
        sent = sum(json.loads(p.communicate(timeout=seconds + 60)[0].strip().splitlines()[-1])['sent'] for _, p in pubs)
        time.sleep(1.0)
        c1, w1 = cpu_seconds(rec.pid), time.monotonic()
        rec.send_signal(signal.SIGINT)
        rec.wait(timeout=60)
    bag = read_bag(work / 'bag', allow_incomplete=False)
    recorded = len(bag.messages)
    return {
        'rate_hz': rate,
        'seconds': seconds,
        'sent': sent,
        'recorded': recorded,
        'lost': sent - recorded,
        'recorder_cpu_pct': 100.0 * (c1 - c0) / (w1 - w0),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--rates', default='1000,3000,5000,8000')
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--publisher', action='store_true', help=argparse.SUPPRESS)
    ap.add_argument('--domain', type=int, help=argparse.SUPPRESS)
    ap.add_argument('--topics', help=argparse.SUPPRESS)
    ap.add_argument('--rate', type=float, help=argparse.SUPPRESS)
    ap.add_argument('--ready', help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.publisher:
        publisher(a.domain, a.topics.split(','), a.rate, a.seconds, a.ready)
        return
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    results = [run(float(r), a.seconds) for r in a.rates.split(',')]
    print(json.dumps(results))


if __name__ == '__main__':
    main()
