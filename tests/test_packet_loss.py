"""Packet loss between the cascade's processes (docs/reliability.md, packet loss): each node in
its own network namespace, nftables dropping 20 % of the UDP packets each namespace receives.
Reliable commands are held back until the lost ones are repaired (long enough, at times, to
crash the vehicle); with the plant's control
subscription best effort some are lost (counted) but none arrives late, and the flight tracks as
without loss. Needs root, ip and nft (apt install nftables; .ci/run installs it): without them
it is skipped with one line saying what is missing, and fails under QUAD_TEST_REQUIRE_SYSTEM=1
(CI). The full table: bench/packet_loss.py."""

import json
import os
import shutil

import pytest
from conftest import needs_from_the_machine

from quad_testkit.faults import NetworkError, fly_over_lossy_network

pytestmark = pytest.mark.graph

LOSS_PCT = 20.0


def _fly(reliability, workdir):
    missing = [tool for tool in ('ip', 'nft') if shutil.which(tool) is None]
    if os.geteuid() != 0 or missing:
        needs_from_the_machine('root, ip and nft for network namespaces (apt install nftables iproute2)')
    try:
        return fly_over_lossy_network('periodic', LOSS_PCT, reliability, 8.0, workdir)
    except NetworkError as e:
        pytest.fail(f'cannot build the lossy network (root, ip and nft: apt install nftables): {e}')


def test_over_a_lossy_link_best_effort_commands_stay_fresh_and_reliable_ones_wait(tmp_path):
    best_effort = _fly('best_effort', tmp_path / 'best_effort')
    reliable = _fly('reliable', tmp_path / 'reliable')
    # Every field in a failure's message (a dict's repr is cut short), to read a CI run's failure.
    print(json.dumps({'best_effort': best_effort, 'reliable': reliable}))
    for r in (best_effort, reliable):
        assert set(r['exit_codes'].values()) == {0}, r
        assert min(r['packets_dropped'].values()) > 20, r  # the loss is real, in every namespace
    assert not best_effort['crashed'] and best_effort['commands_sent'] > 400, best_effort
    # Reliable commands can be held back long enough for the plant's watchdog to cut the motors:
    # the bench saw that crash in event mode, a CI run in periodic mode (at 3.7 s of 6 s). So a
    # crash of the reliable flight is the finding, not a failure; it still sent commands.
    assert reliable['commands_sent'] > 100, reliable
    assert best_effort['commands_lost'] > 0, best_effort  # a lost command is gone...
    assert best_effort['latency_p99_ms'] < 50.0, best_effort  # ...and none waits (8.3 ms in the bench)
    # As without loss (0.012-0.015 m in the bench), scored from the plant's first command: the
    # start can lag the position loop's by seconds over this link (start_lag_s), and then from
    # the end of the catch-up (scored_from_s).
    assert best_effort['rms_m'] < 0.05, best_effort
    # A reliable reader takes commands in order: a lost one holds the later ones back.
    assert reliable['latency_p99_ms'] > 2 * best_effort['latency_p99_ms'], (reliable, best_effort)
