"""Bad bags: truncated, zero-length, random bytes, wrong MCAP profile, a folder without
metadata.yaml. Every ./quad bag subcommand and the player: one clear line on stderr, a non-zero
exit, no traceback, and nothing overwritten."""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest
from bagtools import tree_state
from conftest import run_quad

from quad_bag.store import BagWriter, read_bag
from quad_runner.graph import domain_lease, executable, graph_env


def _good_bag(path):
    from geometry_msgs.msg import WrenchStamped
    from rclpy.serialization import serialize_message

    # Small chunks, so that a file cut in half still holds whole chunks to recover.
    w = BagWriter(path, chunk_size=4096)
    w.add_topic('/control', 'geometry_msgs/msg/WrenchStamped', [])
    w.add_topic('/odom', 'nav_msgs/msg/Odometry', [])
    for k in range(2000):
        m = WrenchStamped()
        m.wrench.force.z = float(k)
        w.write('/control', serialize_message(m), 10**9 + k * 10**6, 10**9 + k * 10**6)
    w.close()
    return path


@pytest.fixture(scope='module')
def inputs(tmp_path_factory):
    root = tmp_path_factory.mktemp('bad')
    good = _good_bag(root / 'good')
    cases = {}
    trunc = root / 'truncated'
    trunc.mkdir()
    data = (good / 'good_0.mcap').read_bytes()
    (trunc / 'truncated_0.mcap').write_bytes(data[: len(data) // 2])
    shutil.copy(good / 'metadata.yaml', trunc / 'metadata.yaml')
    (trunc / 'metadata.yaml').write_text((trunc / 'metadata.yaml').read_text().replace('good_0', 'truncated_0'))
    cases['truncated'] = trunc
    (root / 'zero.mcap').write_bytes(b'')
    cases['zero-length'] = root / 'zero.mcap'
    (root / 'random.mcap').write_bytes(os.urandom(5000))
    cases['random-bytes'] = root / 'random.mcap'
    from mcap.writer import Writer

    with open(root / 'profile.mcap', 'wb') as fh:
        w = Writer(fh)
        w.start(profile='', library='test')
        w.finish()
    cases['wrong-profile'] = root / 'profile.mcap'
    nometa = root / 'nometa'
    nometa.mkdir()
    shutil.copy(good / 'good_0.mcap', nometa / 'nometa_0.mcap')
    cases['no-metadata'] = nometa
    return root, good, cases


def _assert_one_line_failure(out: subprocess.CompletedProcess, what: str) -> None:
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert out.returncode != 0, (what, out.stdout)
    assert len(lines) == 1, (what, out.stderr)
    assert 'Traceback' not in out.stderr and 'Traceback' not in out.stdout, what


CASES = ['truncated', 'zero-length', 'random-bytes', 'wrong-profile', 'no-metadata']


@pytest.mark.parametrize('case', CASES)
@pytest.mark.parametrize('command', ['info', 'traffic', 'compare', 'plot', 'export'])
def test_every_bag_subcommand_fails_in_one_line_and_overwrites_nothing(inputs, case, command):
    root, good, cases = inputs
    before = tree_state(root)
    bad = str(cases[case])
    args = {'compare': ['compare', str(good), bad], 'plot': ['plot', bad], 'export': ['export', bad]}.get(
        command, [command, bad]
    )
    out = run_quad('bag', *args)
    _assert_one_line_failure(out, f'{command} {case}')
    assert tree_state(root) == before


@pytest.mark.parametrize('case', ['zero-length', 'random-bytes', 'wrong-profile'])
def test_repair_refuses_what_is_not_a_bag(inputs, case):
    root, _, cases = inputs
    before = tree_state(root)
    _assert_one_line_failure(run_quad('bag', 'repair', str(cases[case])), case)
    assert tree_state(root) == before


@pytest.mark.parametrize('case', ['truncated', 'no-metadata'])
def test_repair_writes_a_finished_copy_beside_a_damaged_bag(inputs, case):
    _root, _, cases = inputs
    before = tree_state(cases[case])
    out = run_quad('bag', 'repair', str(cases[case]))
    assert out.returncode == 0, out.stderr
    assert tree_state(cases[case]) == before
    target = cases[case].with_name(cases[case].name + '_repaired')
    info = run_quad('bag', 'info', str(target))
    assert info.returncode == 0, info.stderr
    # What comes back is a prefix of what was written, message for message: all 2000 when only
    # metadata.yaml was missing; from the file cut in half, its whole chunks: most of the first
    # half of the messages or more (the summary and index sit at the end), never the last ones.
    from geometry_msgs.msg import WrenchStamped
    from rclpy.serialization import deserialize_message

    values = [deserialize_message(m.data, WrenchStamped).wrench.force.z for m in read_bag(target).of('/control')]
    assert values == [float(k) for k in range(len(values))]
    assert len(values) == 2000 if case == 'no-metadata' else 900 <= len(values) < 2000, len(values)
    shutil.rmtree(target)


@pytest.mark.graph
@pytest.mark.parametrize('case', CASES)
def test_player_fails_in_one_line(inputs, case):
    root, _, cases = inputs
    before = tree_state(root)
    with domain_lease() as dom:
        out = subprocess.run(
            [executable('quad_bag', 'player'), '--ros-args', '-p', f'bag:={cases[case]}'],
            env=graph_env(dom),
            capture_output=True,
            text=True,
            timeout=30,
        )
    _assert_one_line_failure(out, case)
    assert tree_state(root) == before


def test_the_good_bag_works_everywhere(inputs, tmp_path):
    _, good, _ = inputs
    for args in (['info', str(good)], ['traffic', str(good)], ['export', str(good), '--out', str(tmp_path / 'csv')]):
        out = run_quad('bag', *args)
        assert out.returncode == 0, (args, out.stderr)
    assert (tmp_path / 'csv' / 'control.csv').read_text().count('\n') == 2001
