"""Record and replay: the recorder writes real rosbag2 bags that independent readers
read completely; the player publishes them with their timing; unfinished bags are repaired."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import re
import signal
import time

import numpy as np
import pytest
import yaml
from bagtools import ros_domain, spin_until_exit, start, stop, wait_subscribed
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState

from quad_bag.qos import parse_profiles
from quad_bag.store import read_bag
from quad_msgs_util import interfaces

pytestmark = pytest.mark.graph

TOPICS = [
    ('/control', 'geometry_msgs/msg/WrenchStamped'),
    ('/attitude_setpoint', 'sensor_msgs/msg/JointState'),
    ('/odom', 'nav_msgs/msg/Odometry'),
]


def _wrench(k: int) -> WrenchStamped:
    m = WrenchStamped()
    m.header.stamp.sec, m.header.stamp.nanosec = 100 + k, 1000 * k
    m.header.frame_id = 'base_link'
    m.wrench.force.z = 15.0 + 0.01 * k
    m.wrench.torque.x, m.wrench.torque.y, m.wrench.torque.z = 0.001 * k, -0.002 * k, math.pi * k
    return m


def _joint(k: int) -> JointState:
    return JointState(name=['roll', 'pitch', 'yaw', 'thrust'], position=[0.1 * k, -0.1 * k, 0.0, 15.0 + k])


def _odom(k: int) -> Odometry:
    m = Odometry()
    m.header.frame_id, m.child_frame_id = 'odom', 'base_link'
    m.pose.pose.position.x = float(k)
    m.pose.pose.orientation.w = 1.0
    m.pose.covariance[0] = 0.5 * k
    m.twist.twist.angular.z = -0.5 * k
    return m


MAKERS = {'/control': _wrench, '/attitude_setpoint': _joint, '/odom': _odom}
COUNTS = {'/control': 200, '/attitude_setpoint': 50, '/odom': 100}
TIMING_S = 0.005  # the player's timing on an idle machine: arrivals within 5 ms of the recording


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    """A bag of known messages: 200 WrenchStamped at 200 Hz, 50 JointState, 100 Odometry."""
    out = tmp_path_factory.mktemp('rec') / 'known'
    with ros_domain() as (dom, node):
        # Deep histories: the player publishes with the recorded profile, and at rate 5 a keep-1
        # writer lets a busy subscriber lose samples (the loop test then sees another sequence).
        pubs = {t: node.create_publisher(type(MAKERS[t](0)), t, interfaces.MONITOR_QOS) for t, _ in TOPICS}
        rec = start(dom, 'quad_bag', 'recorder', {'output': str(out), 'topics': [t for t, _ in TOPICS]})
        wait_subscribed(node, [t for t, _ in TOPICS], 'recorder', rec)
        sent = {t: [] for t in MAKERS}
        t0 = time.monotonic()
        for k in range(200):
            while time.monotonic() < t0 + k * 0.005:
                time.sleep(0.0005)
            for t in MAKERS:
                if k < COUNTS[t]:
                    msg = MAKERS[t](k)
                    pubs[t].publish(msg)
                    sent[t].append(msg)
        time.sleep(0.5)
        log = stop(rec)
    return out, sent, log, rec.returncode


def test_sigint_finishes_the_bag(recorded):
    out, _, log, code = recorded
    assert code == 0, log
    bag = read_bag(out)
    assert bag.complete and (out / 'metadata.yaml').exists() and (out / 'known_0.mcap').exists()


def test_rosbags_reads_every_message_equal_to_what_was_published(recorded):
    from rosbags.highlevel import AnyReader

    out, sent, _, _ = recorded
    for path in (out, out / 'known_0.mcap'):
        got = {t: [] for t in MAKERS}
        with AnyReader([path]) as reader:
            for conn, _, raw in reader.messages():
                got[conn.topic].append(reader.deserialize(raw, conn.msgtype))
        for t in MAKERS:
            assert len(got[t]) == COUNTS[t] == len(sent[t])
        for a, b in zip(got['/control'], sent['/control']):
            assert (a.header.stamp.sec, a.header.stamp.nanosec) == (b.header.stamp.sec, b.header.stamp.nanosec)
            assert a.header.frame_id == b.header.frame_id
            assert (a.wrench.force.z, a.wrench.torque.x, a.wrench.torque.y, a.wrench.torque.z) == (
                b.wrench.force.z,
                b.wrench.torque.x,
                b.wrench.torque.y,
                b.wrench.torque.z,
            )
        for a, b in zip(got['/attitude_setpoint'], sent['/attitude_setpoint']):
            assert list(a.name) == list(b.name) and list(a.position) == list(b.position)
        for a, b in zip(got['/odom'], sent['/odom']):
            assert a.pose.pose.position.x == b.pose.pose.position.x
            assert list(a.pose.covariance) == list(b.pose.covariance)
            assert a.twist.twist.angular.z == b.twist.twist.angular.z


def test_mcap_ros2_support_decodes_every_message(recorded):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out, sent, _, _ = recorded
    got = {t: [] for t in MAKERS}
    with open(out / 'known_0.mcap', 'rb') as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages():
            got[channel.topic].append(msg)
        stats = reader.get_summary().statistics
    assert stats.message_count == sum(COUNTS.values())
    assert [m.wrench.torque.z for m in got['/control']] == [m.wrench.torque.z for m in sent['/control']]
    assert [list(m.position) for m in got['/attitude_setpoint']] == [
        list(m.position) for m in sent['/attitude_setpoint']
    ]
    assert [m.pose.covariance[0] for m in got['/odom']] == [m.pose.covariance[0] for m in sent['/odom']]


def test_metadata_has_every_version_9_key_and_the_channels_qos(recorded):
    out, _, _, _ = recorded
    info = yaml.safe_load((out / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    for key in (
        'version',
        'storage_identifier',
        'duration',
        'starting_time',
        'message_count',
        'topics_with_message_count',
        'compression_format',
        'compression_mode',
        'relative_file_paths',
        'files',
        'custom_data',
        'ros_distro',
    ):
        assert key in info
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['message_count'] == sum(COUNTS.values())
    bag = read_bag(out)
    for entry in info['topics_with_message_count']:
        meta = entry['topic_metadata']
        assert set(meta) == {'name', 'type', 'serialization_format', 'offered_qos_profiles', 'type_description_hash'}
        assert entry['message_count'] == COUNTS[meta['name']]
        channel = bag.topics[meta['name']]
        assert meta['offered_qos_profiles'] == parse_profiles(channel.qos_yaml)
        assert meta['offered_qos_profiles'][0]['reliability'] == 'reliable'
        assert meta['type_description_hash'] == channel.type_hash and channel.type_hash.startswith('RIHS01_')


def test_player_publishes_every_message_in_order_with_the_recorded_timing(recorded):
    out, sent, _, _ = recorded
    bag = read_bag(out)
    rec = [m for m in bag.messages if m.topic == '/control']
    stalls: list[float] = []
    with ros_domain() as (dom, node):
        got = []
        node.create_subscription(
            WrenchStamped, '/control', lambda m: got.append((time.monotonic(), m)), interfaces.MONITOR_QOS
        )
        player = start(dom, 'quad_bag', 'player', {'bag': str(out), 'topics': ['/control']})
        out_text = spin_until_exit(node, player, stalls=stalls)
    assert player.returncode == 0, out_text
    assert len(got) == len(rec) == COUNTS['/control']
    assert [m.wrench.torque.z for _, m in got] == [m.wrench.torque.z for m in sent['/control']]
    # Timing: each arrival's offset matches the recorded offset, up to one common shift. What
    # a busy machine adds is measured in the same run, on both sides: how far behind its
    # schedule the player published (its own report) and how late the receiver took what came
    # (its spins' overruns). On those, the player's claim: the median within 5 ms plus the
    # typical lateness of both, none early by more than the worst of both, and, as it schedules
    # on absolute times, after an arrival late by four times the typical, one on time again
    # (unless the late one is among the last ten). A player that scheduled each message after
    # the previous one would carry a stall to the end of the bag.
    behind = re.search(r'behind schedule by p50 ([\d.]+) ms, p99 [\d.]+ ms, max ([\d.]+) ms', out_text)
    assert behind, out_text
    player_p50, player_max = (float(x) / 1e3 for x in behind.groups())
    typical = TIMING_S + player_p50 + float(np.median(stalls))
    worst = TIMING_S + player_max + max(stalls)
    arrival = np.array([t for t, _ in got]) - got[0][0]
    recorded_offsets = (np.array([m.log_ns for m in rec]) - rec[0].log_ns) / 1e9
    deviation = arrival - recorded_offsets
    deviation -= np.median(deviation)
    assert np.median(np.abs(deviation)) < typical, (typical, deviation)
    assert deviation.min() > -worst, (worst, deviation)
    late = np.flatnonzero(deviation >= 4 * typical)
    for k in late[late < len(deviation) - 10]:
        assert np.any(np.abs(deviation[k + 1 :]) < typical), (k, typical, deviation)


def test_a_1_khz_topic_recorded_for_10_s_loses_nothing(tmp_path):
    out = tmp_path / 'khz'
    with ros_domain() as (dom, node):
        pub = node.create_publisher(WrenchStamped, '/fast', interfaces.COMMAND_QOS)
        rec = start(dom, 'quad_bag', 'recorder', {'output': str(out), 'topics': ['/fast']})
        wait_subscribed(node, ['/fast'], 'recorder', rec)
        t0 = time.monotonic()
        n = 10000
        for k in range(n):
            while time.monotonic() < t0 + k * 0.001:
                pass
            pub.publish(_wrench(k))
        elapsed = time.monotonic() - t0
        time.sleep(1.0)
        log = stop(rec)
    assert rec.returncode == 0, log
    bag = read_bag(out)
    values = list(bag.of('/fast'))
    assert len(values) == n, (len(values), log)
    assert elapsed < 10.5  # it really was 1 kHz


def test_sigkill_then_repair_gives_a_finished_copy_with_every_complete_chunk(tmp_path):
    out = tmp_path / 'killed'
    with ros_domain() as (dom, node):
        pub = node.create_publisher(WrenchStamped, '/control', interfaces.COMMAND_QOS)
        rec = start(dom, 'quad_bag', 'recorder', {'output': str(out), 'topics': ['/control'], 'flush_period_s': 0.2})
        wait_subscribed(node, ['/control'], 'recorder', rec)
        for k in range(300):
            pub.publish(_wrench(k))
            time.sleep(0.005)
        time.sleep(0.6)  # at least two flushes after the last message
        stop(rec, signal.SIGKILL)
    assert not (out / 'metadata.yaml').exists()
    mcap = out / 'killed_0.mcap'
    digest = hashlib.sha256(mcap.read_bytes()).hexdigest()
    broken = read_bag(mcap)
    assert not broken.complete
    assert len(broken.messages) == 300  # every message was in a flushed chunk
    from conftest import run_quad

    info = run_quad('bag', 'info', str(out / 'killed_0.mcap'))
    assert info.returncode == 1 and 'unfinished' in info.stderr and '/control' in info.stdout
    fixed = run_quad('bag', 'repair', str(out), '--json')
    assert fixed.returncode == 0, fixed.stderr
    import json

    target = json.loads(fixed.stdout)['repaired']
    repaired = read_bag(target, allow_incomplete=False)
    assert len(repaired.messages) == 300
    from pathlib import Path

    from rosbags.highlevel import AnyReader

    with AnyReader([Path(target)]) as reader:
        assert sum(1 for _ in reader.messages()) == 300
    assert hashlib.sha256(mcap.read_bytes()).hexdigest() == digest  # the original is untouched


def _play(out, params: dict, topics=('/control', '/attitude_setpoint', '/odom'), clock=False, until=None):
    """Play the bag with params; return what arrived per topic, with arrival times."""
    from rosgraph_msgs.msg import Clock

    got = {t: [] for t in topics}
    with ros_domain() as (dom, node):
        types = {'/control': WrenchStamped, '/attitude_setpoint': JointState, '/odom': Odometry}
        for t in topics:
            node.create_subscription(
                types[t], t, lambda m, t=t: got[t].append((time.monotonic(), m)), interfaces.MONITOR_QOS
            )
        clocks = []
        if clock:
            node.create_subscription(
                Clock, '/clock', lambda m: clocks.append(m.clock.sec * 10**9 + m.clock.nanosec), 100
            )
        player = start(dom, 'quad_bag', 'player', {'bag': str(out), **params})
        if until is None:
            text = spin_until_exit(node, player)
        else:
            from rclpy.executors import SingleThreadedExecutor

            ex = SingleThreadedExecutor(context=node.context)
            ex.add_node(node)
            deadline = time.monotonic() + 30
            while not until(got) and time.monotonic() < deadline:
                ex.spin_once(timeout_sec=0.01)
            text = stop(player)
    return player, text, got, clocks


def test_player_rate_offset_exclude_and_clock(recorded):
    out = recorded[0]
    bag = read_bag(out)
    offset_ns = bag.start_ns + 200_000_000
    kept = [m for m in bag.messages if m.topic == '/control' and m.log_ns >= offset_ns]
    assert any(m.topic == '/odom' and m.log_ns >= offset_ns for m in bag.messages)
    player, text, got, clocks = _play(
        out, {'rate': 4.0, 'start_offset_s': 0.2, 'exclude': ['/odom'], 'clock': True}, clock=True
    )
    assert player.returncode == 0, text
    # start_offset_s: exactly the messages logged 0.2 s or more after the start, in order.
    assert 0 < len(kept) < COUNTS['/control']
    sent = recorded[1]['/control'][-len(kept) :]
    assert [m.wrench.torque.z for _, m in got['/control']] == [m.wrench.torque.z for m in sent]
    assert got['/odom'] == [] and len(got['/attitude_setpoint']) > 0  # exclude
    # rate 4: the 0.8 s of bag left plays in 0.2 s of wall time. It cannot be early; late, a busy
    # machine can make it (0.59 s seen beside six CPU-bound processes), but not as slow as rate 1.
    span = got['/control'][-1][0] - got['/control'][0][0]
    recorded_span = (kept[-1].log_ns - kept[0].log_ns) / 1e9
    assert recorded_span / 4 - 0.01 <= span < recorded_span
    # clock: bag time from the offset on, every 10 ms (clock_rate_hz 100), never past the end.
    assert len(clocks) >= 0.9 * recorded_span * 100
    assert clocks == sorted(clocks) and clocks[0] >= offset_ns - 10_000_000 and clocks[-1] <= bag.messages[-1].log_ns
    assert np.allclose(np.diff(clocks), 10_000_000)


def test_player_loop_starts_again_at_the_end(recorded):
    out = recorded[0]
    player, text, got, _ = _play(
        out,
        {'loop': True, 'rate': 5.0, 'topics': ['/control']},
        topics=('/control',),
        until=lambda g: len(g['/control']) >= 2 * COUNTS['/control'] + 10,
    )
    values = [m.wrench.torque.z for _, m in got['/control']]
    assert len(values) >= 2 * COUNTS['/control'] + 10, text
    assert player.returncode == 0, text  # a looping player stops cleanly on SIGINT
    # Message k carries torque.z = pi k. The subscription may match after the first loop began,
    # and a starved subscriber may lose some from its queue (seen beside six CPU-bound
    # processes); what looping means holds regardless: each message is one of the bag's, the
    # next one always comes later in the bag or, past its end, from its start again; and the
    # bag began again at least twice.
    n = COUNTS['/control']
    ks = [round(v / math.pi) for v in values]
    assert all(math.pi * k == v and 0 <= k < n for k, v in zip(ks, values))
    steps = [(b - a) % n for a, b in itertools.pairwise(ks)]
    assert all(step >= 1 for step in steps), steps
    assert sum(b < a for a, b in itertools.pairwise(ks)) >= 2, ks


def test_recorder_on_simulated_time_logs_the_sim_clock_and_honours_exclude(tmp_path):
    from rosgraph_msgs.msg import Clock

    out = tmp_path / 'simtime'
    with ros_domain() as (dom, node):
        clock = node.create_publisher(Clock, '/clock', 10)
        control = node.create_publisher(WrenchStamped, '/control', interfaces.COMMAND_QOS)
        odom = node.create_publisher(Odometry, '/odom', interfaces.STATE_QOS)
        rec = start(dom, 'quad_bag', 'recorder', {'output': str(out), 'use_sim_time': True, 'exclude': ['/odom']})
        wait_subscribed(node, ['/clock'], 'recorder', rec)

        def tick(sec: int) -> None:
            c = Clock()
            c.clock.sec = sec
            for _ in range(5):  # the recorder's clock follows the latest /clock it received
                clock.publish(c)
                time.sleep(0.02)

        tick(100)
        wait_subscribed(node, ['/control'], 'recorder', rec)
        for k in range(10):
            control.publish(_wrench(k))
            odom.publish(_odom(k))
        time.sleep(0.5)
        tick(101)
        time.sleep(0.3)
        for k in range(10, 20):
            control.publish(_wrench(k))
        time.sleep(0.5)
        log = stop(rec)
    assert rec.returncode == 0, log
    bag = read_bag(out)
    logged = [m.log_ns for m in bag.messages if m.topic == '/control']
    assert len(logged) == 20, log
    # Log time is the sim clock at arrival: 100 s for the first ten, 101 s after the tick.
    assert all(100 * 10**9 <= t < 101 * 10**9 for t in logged[:10]), logged
    assert all(101 * 10**9 <= t < 102 * 10**9 for t in logged[10:]), logged
    assert '/odom' not in bag.topics


def test_the_recorder_counts_what_was_sent_before_it_matched_and_reports_its_publishers(tmp_path):
    """docs/bags.md, what a bag misses: 50 messages published before the recorder exists are
    counted as missed (publication sequence numbers), the 30 after it matched are recorded, and
    its /diagnostics name the publishers its subscription matched."""
    from diagnostic_msgs.msg import DiagnosticArray

    out, stats_path = tmp_path / 'late', tmp_path / 'recorder_stats.json'
    seen = {}

    def on_diagnostics(msg):
        for status in msg.status:
            if status.name == '/recorder':
                seen.update({kv.key: kv.value for kv in status.values})

    with ros_domain() as (dom, node):
        node.create_subscription(DiagnosticArray, '/diagnostics', on_diagnostics, 10)
        pub = node.create_publisher(WrenchStamped, '/late', interfaces.COMMAND_PUB_QOS)
        for k in range(50):
            pub.publish(_wrench(k))
        params = {'output': str(out), 'topics': ['/late'], 'types': ['geometry_msgs/msg/WrenchStamped']}
        rec = start(dom, 'quad_bag', 'recorder', {**params, 'stats_path': str(stats_path)})
        from rclpy.executors import SingleThreadedExecutor

        ex = SingleThreadedExecutor(context=node.context)
        ex.add_node(node)
        deadline = time.monotonic() + 20.0
        while seen.get('publishers /late') != '1':  # the recorder's own word that it matched
            assert rec.poll() is None and time.monotonic() < deadline, (seen, rec.poll())
            ex.spin_once(timeout_sec=0.05)
        for k in range(50, 80):
            pub.publish(_wrench(k))
            ex.spin_once(timeout_sec=0.01)
        time.sleep(1.0)
        log = stop(rec)
    assert rec.returncode == 0, log
    assert len(list(read_bag(out).of('/late'))) == 30, log
    stats = json.loads(stats_path.read_text())
    assert stats['recorded'] == {'/late': 30} and stats['missed_before_first'] == {'/late': 50}, stats
    assert stats['missed_in_gaps'] == {} and "sent but never received: {'/late': 50}" in log, log
