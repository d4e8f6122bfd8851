"""The recorder SIGKILLed mid-flight and restarted (docs/reliability.md, node kill): the flight
goes on, the killed bag is repaired with every message up to its last flushed chunk (at most
flush_period_s lost), and the restarted recorder writes a new bag, never over the first."""

import pytest
from conftest import command_stamps, kill_node, longest_stamp_gap, restart_node

from quad_bag.store import read_bag, repair
from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly

FLUSH_S = 1.0  # the recorder's default flush_period_s
SLACK_S = 0.5  # a loaded machine's scheduling delay
PERIOD_S = 0.01  # the demo's attitude loop at 100 Hz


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
    before = read_bag(repair(first), allow_incomplete=False).of('/control')
    after = read_bag(second, allow_incomplete=False).of('/control')
    # A gap in the commands' own stamps is a command lost, unless the attitude loop itself
    # skipped samples (counted as missed). A gap in log times alone is the recorder receiving late:
    # in one CI run the just-restarted recorder took 0.34 s, and the stamps were not read then.
    longest_allowed_gap = 0.2 + PERIOD_S * f.node_stats['attitude_controller']['samples_missed']
    # Everything up to the last flush before the kill is in the repaired bag, without a gap.
    assert before[-1].log_ns * 1e-9 >= t_kill - FLUSH_S - SLACK_S, t_kill - before[-1].log_ns * 1e-9
    assert longest_stamp_gap(before) < longest_allowed_gap
    # The new recorder takes over once it has matched the publishers, and records to the end.
    # How soon it matches is the new process's start and discovery: 2.1 s beside four busy
    # processes once (287 commands, where this asked for 300). What it records once matched is
    # every command, without a gap, to the end of the flight (5 s after the restart).
    first_after, last_after = after[0].log_ns * 1e-9, after[-1].log_ns * 1e-9
    assert t_restart <= first_after <= t_restart + 5.0, first_after - t_restart
    assert longest_stamp_gap(after) < longest_allowed_gap
    assert last_after >= t_restart + 4.0, last_after - t_restart
    stamps = command_stamps(after)
    assert len(after) >= 0.95 * (stamps[-1] - stamps[0]) / PERIOD_S, len(after)
