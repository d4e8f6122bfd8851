"""The recorder SIGKILLed mid-flight and restarted (docs/reliability.md, node kill): the flight
goes on, the killed bag is repaired with every message up to its last flushed chunk (at most
flush_period_s lost), and the restarted recorder writes a new bag, never over the first."""

import itertools

import pytest
from conftest import kill_node, restart_node

from quad_bringup.core.scenarios import get_scenario
from quad_bringup.graph import fly
from quad_msgs_util.bag.store import read_bag, repair

FLUSH_S = 1.0  # the recorder's default flush_period_s
SLACK_S = 0.5  # a loaded machine's scheduling delay


@pytest.mark.graph
def test_a_killed_recorder_loses_at_most_its_last_flush_and_a_restart_writes_a_new_bag(tmp_path):
    first, second = tmp_path / 'bag', tmp_path / 'bag_after_restart'

    f = fly(
        get_scenario('demo'),
        'periodic',
        10.0,
        workdir=tmp_path / 'run',
        record=first,
        actions=[(4.0, kill_node('recorder')), (5.0, restart_node('recorder', lambda _: ['-p', f'output:={second}']))],
    )
    (_, t_kill), (_, t_restart) = f.actions  # wall clock (s), as the bags' log times
    assert f.node_stats['plant']['crashed'] is None and f.exit_codes['recorder'] == 0, f.exit_codes
    assert not (first / 'metadata.yaml').exists()
    before = [m.log_ns * 1e-9 for m in read_bag(repair(first), allow_incomplete=False).of('/control')]
    after = [m.log_ns * 1e-9 for m in read_bag(second, allow_incomplete=False).of('/control')]
    # Everything up to the last flush before the kill is in the repaired bag, without a gap.
    assert before[-1] >= t_kill - FLUSH_S - SLACK_S, t_kill - before[-1]
    assert max(b - a for a, b in itertools.pairwise(before)) < 0.2
    # The new recorder takes over once it has matched the publishers, and records to the end.
    # How soon it matches is the new process's start and discovery: 2.1 s beside four busy
    # processes once (287 commands, where this asked for 300). What it records once matched is
    # every command, without a gap, to the end of the flight (5 s after the restart).
    assert t_restart <= after[0] <= t_restart + 5.0, after[0] - t_restart
    assert max(b - a for a, b in itertools.pairwise(after)) < 0.2
    assert after[-1] >= t_restart + 4.0, after[-1] - t_restart
    assert len(after) >= 0.95 * 100 * (after[-1] - after[0]), len(after)  # 100 Hz
