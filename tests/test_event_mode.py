"""Event mode over the headless lockstep: far fewer messages at bounded cost, deterministic
for a seed (docs/triggers.md)."""

import numpy as np
import pytest

from quad_attitude_ctl.core.triggers import make_trigger
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario


@pytest.fixture(scope='module')
def demo_runs():
    s = get_scenario('demo')
    return simulate(s, 'periodic').report(), simulate(s, 'event').report()


def test_event_mode_sends_far_fewer_messages_with_bounded_error(demo_runs):
    periodic, event = demo_runs
    assert periodic['control']['sent'] == periodic['samples']
    assert event['control']['sent'] < 0.2 * periodic['control']['sent']
    assert event['tracking']['rms_m'] <= 1.2 * periodic['tracking']['rms_m']
    bounds = get_scenario('demo').trigger_params
    assert event['control']['min_inter_event_s'] >= bounds['min_inter_event_s'] - 1e-9
    assert event['control']['max_inter_event_s'] <= bounds['max_silence_s'] + 1e-9


def test_heartbeats_come_exactly_after_the_maximum_silence():
    # A noiseless hover: once settled the command stops moving and only heartbeats are sent.
    s = get_scenario('hover')
    r = simulate(s, 'event', duration_s=10.0)
    period, silence = 1.0 / s.inner_rate_hz, make_trigger(s.trigger, s.trigger_params).p.max_silence_s
    sends = np.nonzero(r.reason[:, 0] != 0)[0]
    beats = np.nonzero(r.reason[:, 0] == 2)[0]
    assert len(beats) >= 5  # the quiet stretches do reach the heartbeat
    for k in beats:
        previous = sends[sends < k][-1]
        assert (k - previous) * period == pytest.approx(silence, abs=0.5 * period)
    # And no gap between sends is longer than the silence.
    assert np.max(np.diff(sends)) * period <= silence + 0.5 * period


def test_lockstep_is_deterministic_for_a_seed():
    s = get_scenario('demo').with_changes(duration_s=3.0)
    a, b = simulate(s, 'event'), simulate(s, 'event')
    assert np.array_equal(a.position, b.position) and np.array_equal(a.reason, b.reason)
    c = simulate(s.with_changes(seed=2), 'event')
    assert not np.array_equal(a.position, c.position)


def test_state_error_trigger_in_closed_loop_and_its_sigma1():
    # The demo flown with the state-error rule instead of its relative rule (docs/triggers.md).
    s = get_scenario('demo').with_changes(duration_s=10.0)
    periodic = simulate(s, 'periodic').report()

    def fly(sigma1: float) -> dict:
        params = {'sigma0': 1e-3, 'sigma1': sigma1, 'min_inter_event_s': 0.02, 'max_silence_s': 0.3}
        return simulate(s.with_changes(trigger='state_error', trigger_params=params), 'event').report()

    plain, relative = fly(0.0), fly(10.0)
    for r in (plain, relative):
        # Measured 116 and 88 of 1001 sends at 1.19x and 1.27x the periodic RMS: a rule that
        # fires on noise sends most samples, one that never fires drifts away.
        assert 0.03 * periodic['control']['sent'] < r['control']['sent'] < 0.2 * periodic['control']['sent']
        assert r['tracking']['rms_m'] < 1.5 * periodic['tracking']['rms_m']
    # sigma1 raises the threshold where the tracking error is large: fewer sends.
    assert relative['control']['sent'] < 0.9 * plain['control']['sent']
