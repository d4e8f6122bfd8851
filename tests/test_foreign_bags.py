"""Bags written by another rosbag2 implementation (rosbags' rosbag2 writer, MCAP storage,
metadata version 9 -- the format `ros2 bag record` writes): the bag tools and the player read
them like our own."""

from __future__ import annotations

import json

import pytest
from bagtools import ros_domain, spin_until_exit, start
from conftest import run_quad

from quad_msgs_util import interfaces


@pytest.fixture(scope='module')
def foreign_bag(tmp_path_factory):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    ts = get_typestore(Stores.ROS2_JAZZY)
    Wrench = ts.types['geometry_msgs/msg/WrenchStamped']
    Header = ts.types['std_msgs/msg/Header']
    Time = ts.types['builtin_interfaces/msg/Time']
    Vector3 = ts.types['geometry_msgs/msg/Vector3']
    WrenchT = ts.types['geometry_msgs/msg/Wrench']
    path = tmp_path_factory.mktemp('foreign') / 'rosbags_written'
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection('/control', Wrench.__msgtype__, typestore=ts)
        for k in range(100):
            msg = Wrench(
                Header(Time(k, 0), 'base_link'), WrenchT(Vector3(0.0, 0.0, 10.0 + k), Vector3(0.001 * k, 0.0, 0.0))
            )
            w.write(conn, 10**9 + k * 10_000_000, ts.serialize_cdr(msg, Wrench.__msgtype__))
    return path


def test_bag_tools_read_a_foreign_bag(foreign_bag):
    info = run_quad('bag', 'info', str(foreign_bag), '--json')
    assert info.returncode == 0, info.stderr
    topics = {t['name']: t for t in json.loads(info.stdout)['topics']}
    assert topics['/control']['count'] == 100 and topics['/control']['type'] == 'geometry_msgs/msg/WrenchStamped'
    traffic = run_quad('bag', 'traffic', str(foreign_bag), '--json')
    assert traffic.returncode == 0, traffic.stderr
    assert json.loads(traffic.stdout)['control']['sent'] == 100


@pytest.mark.graph
def test_player_plays_a_foreign_bag(foreign_bag):
    from geometry_msgs.msg import WrenchStamped

    with ros_domain() as (dom, node):
        got = []
        node.create_subscription(
            WrenchStamped, '/control', lambda m: got.append(m.wrench.force.z), interfaces.MONITOR_QOS
        )
        player = start(dom, 'quad_bag', 'player', {'bag': str(foreign_bag), 'rate': 4.0})
        log = spin_until_exit(node, player)
    assert player.returncode == 0, log
    assert got == [10.0 + k for k in range(100)]
