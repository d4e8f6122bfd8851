"""player: publish a rosbag2 MCAP bag with its recorded timing (``ros2 bag play`` for this suite).

    ros2 run quad_bag player --ros-args -p bag:=flight1 -p rate:=2.0

Starts paused until every played topic has ``wait_subscribers`` matched subscribers (or
``wait_timeout_s`` passes), so nothing is lost at the start; then publishes each message at its
recorded log time scaled by ``rate``, from ``start_offset_s`` on, optionally looping and
publishing ``/clock`` from bag time. Exits 0 at the end (unless looping) or on SIGINT/SIGTERM.
"""

from __future__ import annotations

import time
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from quad_bag.qos import parse_profiles
from quad_bag.schema import SchemaError, message_class
from quad_bag.settings import PlayerSettings
from quad_bag.store import BagError, read_bag
from quad_core.timing import DurationHistogram
from quad_node_framework.node_support import QuadNode, StartupError, declare_settings, run_node, stop_requested

_RELIABILITY = {'reliable': ReliabilityPolicy.RELIABLE, 'best_effort': ReliabilityPolicy.BEST_EFFORT}
_DURABILITY = {'transient_local': DurabilityPolicy.TRANSIENT_LOCAL, 'volatile': DurabilityPolicy.VOLATILE}


def _qos(profiles: list[dict]) -> QoSProfile:
    p = profiles[0] if profiles else {}
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=max(int(p.get('depth', 10) or 10), 100),
        reliability=_RELIABILITY.get(p.get('reliability'), ReliabilityPolicy.RELIABLE),
        durability=_DURABILITY.get(p.get('durability'), DurabilityPolicy.VOLATILE),
    )


class PlayerNode(QuadNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__('player', **node_options)
        s = declare_settings(self, PlayerSettings)
        path, self.rate, self.offset, self.loop = s.bag, s.rate, s.start_offset_s, s.loop
        include, exclude = [t for t in s.topics if t], {t for t in s.exclude if t}
        self.clock, self.clock_rate = s.clock, s.clock_rate_hz
        self.wait_subscribers, self.wait_timeout = s.wait_subscribers, s.wait_timeout_s
        if not path:
            raise StartupError('parameter bag is required (-p bag:=FOLDER)')
        try:
            self.bag = read_bag(path, allow_incomplete=False)
        except BagError as e:
            raise StartupError(str(e)) from None
        names = [t for t in self.bag.topics if (not include or t in include) and t not in exclude]
        missing = [t for t in include if t not in self.bag.topics]
        if missing:
            raise StartupError(f'{", ".join(missing)} not in the bag (it has {", ".join(self.bag.topics)})')
        self.pubs: dict[str, Any] = {}
        for name in names:
            info = self.bag.topics[name]
            try:
                cls = message_class(info.type)
            except SchemaError as e:
                raise StartupError(str(e)) from None
            self.pubs[name] = self.create_publisher(cls, name, _qos(parse_profiles(info.qos_yaml)))
        self.clock_pub = self.create_publisher(Clock, '/clock', 10) if self.clock else None
        self.messages = [
            m
            for m in self.bag.messages
            if m.topic in self.pubs and m.log_ns >= self.bag.start_ns + int(self.offset * 1e9)
        ]
        self.published = 0
        self.behind = DurationHistogram()  # each publish after its due time (s, steady clock)
        self.get_logger().info(f'{path}: {len(self.messages)} messages on {len(self.pubs)} topics, rate {self.rate:g}')

    def wait_for_subscribers(self, executor: Any) -> None:
        deadline = time.monotonic() + self.wait_timeout
        while not stop_requested() and time.monotonic() < deadline:
            if all(p.get_subscription_count() >= self.wait_subscribers for p in self.pubs.values()):
                time.sleep(0.2)  # matched on our side; give the other side a moment too
                return
            executor.spin_once(timeout_sec=0.05)
        if not stop_requested():
            lonely = [t for t, p in self.pubs.items() if p.get_subscription_count() < self.wait_subscribers]
            if lonely:
                self.get_logger().warning(f'playing without enough subscribers on {", ".join(lonely)}')

    def play(self, executor: Any) -> None:
        self.wait_for_subscribers(executor)
        if not self.messages:
            return
        while not stop_requested():
            first = self.messages[0].log_ns
            start = time.monotonic()
            next_clock = first
            clock_step = int(1e9 / self.clock_rate)
            for m in self.messages:
                due = start + (m.log_ns - first) / 1e9 / self.rate
                while True:
                    if stop_requested():
                        return
                    if self.clock_pub is not None and next_clock <= m.log_ns:
                        clock_due = start + (next_clock - first) / 1e9 / self.rate
                        if time.monotonic() >= clock_due:
                            c = Clock()
                            c.clock.sec, c.clock.nanosec = divmod(next_clock, 1_000_000_000)
                            self.publish_counted(self.clock_pub, c)
                            next_clock += clock_step
                            continue
                        wait_until = min(due, clock_due)
                    else:
                        wait_until = due
                    delay = wait_until - time.monotonic()
                    if delay <= 0 and wait_until == due:
                        break
                    if delay > 0:
                        time.sleep(min(delay, 0.05))
                self.publish_counted(self.pubs[m.topic], m.data)
                self.behind.add(time.monotonic() - due)
                self.published += 1
            if not self.loop:
                time.sleep(0.2)  # let reliable transports deliver the tail before exit
                return

    def close(self) -> None:
        said = f'published {self.published} messages'
        if self.behind.count:  # how well this machine let the player keep the recorded timing
            b = self.behind
            p50, p99, worst = (1e3 * x for x in (b.percentile(50), b.percentile(99), b.maximum))
            said += f', behind schedule by p50 {p50:.3f} ms, p99 {p99:.3f} ms, max {worst:.3f} ms'
        self.get_logger().info(said)


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(PlayerNode, args, loop=lambda node, ex: node.play(ex), executor_kind='single'))


if __name__ == '__main__':
    main()
