"""Event mode over the headless lockstep: far fewer messages at bounded cost, deterministic
for a seed (docs/triggers.md)."""

import numpy as np
import pytest

from quad_bringup.core.lockstep import simulate
from quad_bringup.core.scenarios import get_scenario


@pytest.fixture(scope='module')
def demo_runs():
    s = get_scenario('demo')
    return simulate(s, 'periodic').report(), simulate(s, 'event').report()


def test_event_mode_sends_far_fewer_messages_with_bounded_error(demo_runs):
    periodic, event = demo_runs
    assert periodic['control']['sent'] == periodic['samples']
    assert event['control']['sent'] < 0.2 * periodic['control']['sent']
    assert event['tracking']['rms_m'] <= 1.2 * periodic['tracking']['rms_m']
    assert event['control']['min_inter_event_s'] >= 0.02 - 1e-9
    assert event['control']['max_inter_event_s'] <= 0.3 + 1e-9
    assert event['control']['events'] + event['control']['heartbeats'] == event['control']['sent']


def test_lockstep_is_deterministic_for_a_seed():
    s = get_scenario('demo').with_changes(duration_s=3.0)
    a, b = simulate(s, 'event'), simulate(s, 'event')
    assert np.array_equal(a.position, b.position) and np.array_equal(a.reason, b.reason)
    c = simulate(s.with_changes(seed=2), 'event')
    assert not np.array_equal(a.position, c.position)
