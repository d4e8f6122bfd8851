"""recorder: record topics into a rosbag2-compatible MCAP bag (``ros2 bag record`` for this suite).

    ros2 run quad_bag recorder --ros-args -p output:=flight1 -p topics:="['odom', 'control']"

Empty ``topics`` records every topic, subscribing to new ones as they appear. Subscriptions are
raw (the CDR bytes are stored as received) with a QoS that matches what the publishers offer.
Log time is the receive time on the node clock (with ``use_sim_time`` nothing is recorded before
the first /clock); publish time is the sender's source timestamp. Chunks are flushed every
``flush_period_s``, so a killed recorder leaves every flushed chunk readable
(``./quad bag repair`` finishes such a bag). SIGINT/SIGTERM finish the file and metadata.yaml.

On /diagnostics the recorder reports, per topic, how many publishers its subscription has matched
and how many messages it recorded and missed. A reader matches a new writer a moment after the
writer matched the reader (seconds on a loaded machine), and a volatile reader gets nothing the
writer sent before; the publishers' sequence numbers tell how many such messages the bag lacks
(docs/bags.md, what a bag misses).
"""

from __future__ import annotations

import json
import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from quad_bag.qos import profile_dict
from quad_bag.schema import SchemaError, message_class
from quad_bag.settings import RecorderSettings
from quad_bag.store import BagError, BagWriter
from quad_node_framework.node_support import (
    DIAGNOSTICS_PERIOD_S,
    QuadNode,
    StartupError,
    declare_settings,
    run_node,
    stop_requested,
)

# How long the drain loop sleeps when nothing was waiting (bounds the added receive delay).
IDLE_SLEEP_S = 0.001


class RecorderNode(QuadNode):
    def __init__(self, **node_options: Any) -> None:
        super().__init__('recorder', **node_options)
        s = declare_settings(self, RecorderSettings)
        output, self.stats_path, self.depth = s.output, s.stats_path, s.queue_depth
        self.discovery_period, self.flush_period = s.discovery_period_s, s.flush_period_s
        self.topics = [self.resolve_topic_name(t) for t in s.topics if t]
        self.exclude = {self.resolve_topic_name(t) for t in s.exclude if t}
        types = [t for t in s.types if t]
        if not output:
            output = time.strftime('bag_%Y_%m_%d-%H_%M_%S')
        try:
            self.writer = BagWriter(output)
        except BagError as e:
            raise StartupError(str(e)) from None
        self.write_error = ''
        self.lost = 0  # messages taken after a write failed
        self.matched: dict[str, int] = {}  # topic -> publishers its subscription has matched
        self.sequence: dict[str, int] = {}  # topic -> the last publication sequence number taken
        self.missed_before: dict[str, int] = {}  # topic -> sent before its first recorded message
        self.missed_gaps: dict[str, int] = {}  # topic -> skipped sequence numbers after that
        self.several_publishers: set[str] = set()  # topics whose sequence numbers cannot be told apart
        self.diagnostics_timer.cancel()  # run() publishes them (its loop does not spin on wall time)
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
        if isinstance(info, dict):
            self.count_missed(topic, info.get('publication_sequence_number'))
        if self.write_error:
            self.lost += 1
            return
        try:
            self.writer.write(topic, data, log_ns, publish_ns or log_ns)
        except OSError as e:
            self.stop_writing(e)

    def count_missed(self, topic: str, sequence: int | None) -> None:
        """Account for what the publisher sent and this recorder never got, from the writer's
        sequence numbers (1, 2, ...): before the first message taken, and gaps after it. Only on
        topics that never had more than one publisher: several writers' numbers interleave."""
        if not sequence or topic in self.several_publishers:
            return
        last = self.sequence.get(topic)
        if last is None:
            self.missed_before[topic] = sequence - 1
        elif sequence > last + 1:
            self.missed_gaps[topic] = self.missed_gaps.get(topic, 0) + sequence - last - 1
        elif sequence <= last:  # a restarted publisher, counting from 1 again
            self.missed_gaps[topic] = self.missed_gaps.get(topic, 0) + sequence - 1
        self.sequence[topic] = sequence

    def refresh_matched(self) -> bool:
        """The publishers each subscription has matched now; whether any count changed."""
        changed = False
        for topic, sub in self.subs.items():
            n = sub.get_publisher_count() if sub is not None else 0
            if self.matched.get(topic) != n:
                self.matched[topic] = n
                changed = True
            if n > 1 and topic not in self.several_publishers:
                self.several_publishers.add(topic)
                for counts in (self.sequence, self.missed_before, self.missed_gaps):
                    counts.pop(topic, None)
        return changed

    def recorded(self) -> dict[str, int]:
        return {t.name: t.count for t in self.writer.topics.values()}

    def diagnostic_values(self) -> dict[str, Any]:
        recorded = self.recorded()
        values: dict[str, Any] = {}
        for topic in sorted(t for t, sub in self.subs.items() if sub is not None):
            values[f'publishers {topic}'] = self.matched.get(topic, 0)
            values[f'recorded {topic}'] = recorded.get(topic, 0)
            missed = self.missed_before.get(topic, 0) + self.missed_gaps.get(topic, 0)
            if missed:
                values[f'missed {topic}'] = missed
        if self.write_error:
            values['not recorded after the write error'] = self.lost
        return values

    def health(self) -> tuple[int, str]:
        if self.write_error:
            return DiagnosticStatus.ERROR, f'cannot write: {self.write_error}'
        return DiagnosticStatus.OK, 'recording'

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
        next_diagnostics = now
        while not stop_requested():
            n = self.drain()
            now = time.monotonic()
            if now >= next_discovery:
                self.discover()
                if self.refresh_matched():
                    next_diagnostics = now  # a new match is news: who waits for it need not wait 1 s
                next_discovery = now + self.discovery_period
            if now >= next_diagnostics:
                self.publish_diagnostics()
                next_diagnostics = now + DIAGNOSTICS_PERIOD_S
            if now >= next_flush:
                self.flush()
                next_flush = now + self.flush_period
            if self.use_sim_time:
                executor.spin_once(timeout_sec=0.0)
            if n == 0:
                time.sleep(IDLE_SLEEP_S)
        self.drain()

    def close(self) -> None:
        counts = self.recorded()
        self.write_stats(counts)
        if self.write_error:
            self.writer.abandon()
            self.get_logger().error(
                f'bag {self.writer.folder} unfinished ({self.write_error}): {sum(counts.values())} messages taken '
                f'before the failure, {self.lost} after it not recorded'
            )
            return
        self.writer.close()
        missed = {t: self.missed_before.get(t, 0) + self.missed_gaps.get(t, 0) for t in counts}
        missed = {t: n for t, n in missed.items() if n}
        self.get_logger().info(
            f'bag {self.writer.folder} finished: {sum(counts.values())} messages {counts}'
            + (f'; sent but never received: {missed}' if missed else '')
        )

    def write_stats(self, counts: dict[str, int]) -> None:
        if not self.stats_path:
            return
        stats = {
            'recorded': counts,
            'missed_before_first': self.missed_before,
            'missed_in_gaps': self.missed_gaps,
            'not_accounted': sorted(self.several_publishers),  # more than one publisher
            'not_recorded_after_write_error': self.lost,
            'write_error': self.write_error or None,
        }
        try:
            with open(self.stats_path, 'w') as fh:
                json.dump(stats, fh)
        except OSError as e:
            self.get_logger().error(f'cannot write stats_path {self.stats_path}: {e.strerror or e}')


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(RecorderNode, args, loop=lambda node, ex: node.run(ex), executor_kind='single'))


if __name__ == '__main__':
    main()
