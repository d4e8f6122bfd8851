"""recorder: record topics into a rosbag2-compatible MCAP bag (``ros2 bag record`` for this suite).

    ros2 run quad_msgs_util recorder --ros-args -p output:=flight1 -p topics:="['odom', 'control']"

Empty ``topics`` records every topic, subscribing to new ones as they appear. Subscriptions are
raw (the CDR bytes are stored as received) with a QoS that matches what the publishers offer.
Log time is the receive time on the node clock (with ``use_sim_time`` nothing is recorded before
the first /clock); publish time is the sender's source timestamp. Chunks are flushed every
``flush_period_s``, so a killed recorder leaves every flushed chunk readable
(``./quad bag repair`` finishes such a bag). SIGINT/SIGTERM finish the file and metadata.yaml.
"""

from __future__ import annotations

import time
from typing import Any

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from .bag.qos import profile_dict
from .bag.schema import SchemaError, message_class
from .bag.store import BagError, BagWriter
from .node_support import QuadNode, StartupError, declare, run_node, stop_requested

# How long the drain loop sleeps when nothing was waiting (bounds the added receive delay).
IDLE_SLEEP_S = 0.001


class RecorderNode(QuadNode):
    def __init__(self) -> None:
        super().__init__('recorder')
        output = declare(self, 'output', '', 'bag folder to create (default: bag_<date>_<time>)')
        self.topics = list(
            declare(
                self,
                'topics',
                [''],
                'topics to record (relative names resolve in the node namespace); empty: every topic, as they appear',
            )
        )
        types = list(
            declare(
                self,
                'types',
                [''],
                'optional message types of topics, in the same order '
                '(pkg/msg/Type): subscribe before any publisher appears',
            )
        )
        self.exclude = set(declare(self, 'exclude', [''], 'topics never recorded'))
        self.discovery_period = declare(
            self, 'discovery_period_s', 0.2, 'how often to look for new topics (s)', 0.01, 60.0
        )
        self.flush_period = declare(
            self, 'flush_period_s', 1.0, 'how often chunks are written to disk (s)', 0.01, 3600.0
        )
        self.depth = declare(self, 'queue_depth', 1000, 'subscription queue depth per topic', 1, 1000000)
        self.topics = [self.resolve_topic_name(t) for t in self.topics if t]
        self.exclude = {self.resolve_topic_name(t) for t in self.exclude if t}
        types = [t for t in types if t]
        if types and len(types) != len(self.topics):
            raise StartupError(f'types has {len(types)} entries for {len(self.topics)} topics')
        if not output:
            output = time.strftime('bag_%Y_%m_%d-%H_%M_%S')
        try:
            self.writer = BagWriter(output)
        except BagError as e:
            raise StartupError(str(e)) from None
        self.write_error = ''
        self.lost = 0  # messages taken after a write failed
        self.exit_code = 0
        self.subs: dict[str, Any] = {}
        self.pending: dict[str, tuple[str, Any]] = {}
        self.use_sim_time = self.get_parameter('use_sim_time').value
        for topic, type_name in zip(self.topics, types):
            self._subscribe(topic, type_name)
        self.get_logger().info(
            f'recording {", ".join(self.topics) if self.topics else "all topics"} into {self.writer.folder}'
        )
        self.discover()

    def _clock_ready(self) -> bool:
        return not self.use_sim_time or self.get_clock().now().nanoseconds > 0

    def discover(self) -> None:
        if not self._clock_ready():
            return
        for topic, types in self.get_topic_names_and_types():
            if topic in self.subs or topic in self.exclude or not types:
                continue
            if self.topics and topic not in self.topics:
                continue
            if not self.topics and any(part.startswith('_') for part in topic.split('/')):
                continue  # hidden topics, as ros2 bag record -a
            if not self.get_publishers_info_by_topic(topic):
                continue
            self._subscribe(topic, types[0])

    def _matching_qos(self, topic: str) -> QoSProfile:
        offered = [i.qos_profile for i in self.get_publishers_info_by_topic(topic)]
        reliable = bool(offered) and all(q.reliability == ReliabilityPolicy.RELIABLE for q in offered)
        latched = bool(offered) and all(q.durability == DurabilityPolicy.TRANSIENT_LOCAL for q in offered)
        return QoSProfile(
            history=HistoryPolicy.KEEP_LAST,
            depth=self.depth,
            reliability=ReliabilityPolicy.RELIABLE if reliable or not offered else ReliabilityPolicy.BEST_EFFORT,
            durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE,
        )

    def _subscribe(self, topic: str, type_name: str) -> None:
        try:
            cls = message_class(type_name)
        except SchemaError as e:
            self.get_logger().warning(f'not recording {topic}: {e}')
            self.subs[topic] = None
            return
        qos = self._matching_qos(topic)
        self.subs[topic] = self.create_subscription(
            cls, topic, lambda data, info, t=topic: self.on_message(t, data, info), qos, raw=True
        )
        self.pending[topic] = (type_name, qos)

    def on_message(self, topic: str, data: bytes, info: dict) -> None:
        received = info.get('received_timestamp', 0) if isinstance(info, dict) else 0
        # On wall time the middleware's receive stamp is the node clock's reading at arrival.
        log_ns = int(received) if received and not self.use_sim_time else self.get_clock().now().nanoseconds
        if topic in self.pending:
            type_name, qos = self.pending.pop(topic)
            # The offered QoS of the publishers that exist now (what rosbag2 stores).
            offered = [profile_dict(i.qos_profile) for i in self.get_publishers_info_by_topic(topic)]
            try:
                self.writer.add_topic(topic, type_name, offered or [profile_dict(qos)])
            except SchemaError as e:  # its .msg definition is not installed: the bag could not be read
                self.get_logger().warning(f'not recording {topic}: {e}')
                self.destroy_subscription(self.subs[topic])
                self.subs[topic] = None
                return
        publish_ns = int(info.get('source_timestamp', 0)) if isinstance(info, dict) else 0
        if self.write_error:
            self.lost += 1
            return
        try:
            self.writer.write(topic, data, log_ns, publish_ns or log_ns)
        except OSError as e:
            self.stop_writing(e)

    def flush(self) -> None:
        if self.writer.closed or self.write_error:
            return
        try:
            self.writer.flush()
        except OSError as e:
            self.stop_writing(e)

    def stop_writing(self, error: OSError) -> None:
        """A write failed (the disk is full): one error line, nothing more is written, and the
        bag keeps every chunk already on disk (./quad bag repair); the recorder keeps taking
        messages, so no publisher waits for it, counts them as lost and exits 1
        (docs/reliability.md, disk full)."""
        self.write_error = f'{error.strerror or error}'
        self.exit_code = 1
        self.get_logger().error(
            f'cannot write {self.writer.folder}: {self.write_error}; recording stopped, the bag up to its last '
            f'chunk on disk is kept (./quad bag repair {self.writer.folder})'
        )

    def drain(self) -> int:
        """Take every message waiting on every subscription; return how many.

        One executor wait per message is what made the recorder expensive (measured: 58 % of a
        core at 5000 messages/s); taking all that is queued per wake-up costs a fraction."""
        n = 0
        for topic, sub in list(self.subs.items()):
            if sub is None:
                continue
            while True:
                try:
                    with sub.handle:
                        taken = sub.handle.take_message(sub.msg_type, True)
                except Exception:
                    break
                if taken is None:
                    break
                self.on_message(topic, taken[0], taken[1])
                n += 1
        return n

    def run(self, executor: Any) -> None:
        """Drain the subscriptions, discover new topics and flush chunks on schedule, until a
        stop is requested. The executor only runs for /clock on simulated time."""
        now = time.monotonic()
        next_discovery, next_flush = now + self.discovery_period, now + self.flush_period
        while not stop_requested():
            n = self.drain()
            now = time.monotonic()
            if now >= next_discovery:
                self.discover()
                next_discovery = now + self.discovery_period
            if now >= next_flush:
                self.flush()
                next_flush = now + self.flush_period
            if self.use_sim_time:
                executor.spin_once(timeout_sec=0.0)
            if n == 0:
                time.sleep(IDLE_SLEEP_S)
        self.drain()

    def close(self) -> None:
        counts = {t.name: t.count for t in self.writer.topics.values()}
        if self.write_error:
            self.writer.abandon()
            self.get_logger().error(
                f'bag {self.writer.folder} unfinished ({self.write_error}): {sum(counts.values())} messages taken '
                f'before the failure, {self.lost} after it not recorded'
            )
            return
        self.writer.close()
        self.get_logger().info(f'bag {self.writer.folder} finished: {sum(counts.values())} messages {counts}')


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(RecorderNode, args, loop=lambda node, ex: node.run(ex), executor_kind='single'))


if __name__ == '__main__':
    main()
