"""Paper 003 (docs/papers.md §4): with the event-triggered adaptive fuzzy attitude loop the
attitude controller updates at most 778 times per 10,000 samples (the paper's count), position
errors stay under 0.03 m after the transient, and the minimum inter-event time is at least one
sample. Full 10 s scenario (10,000 samples at 1 kHz), about 4 s per run here."""

import numpy as np
import pytest

from quad_attitude_ctl.core.base import make_inner
from quad_attitude_ctl.core.triggers import make_trigger
from quad_core.testing import perturbed_measurement
from quad_core.vehicles import PAPER003
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario


@pytest.fixture(scope='module')
def runs():
    s = get_scenario('paper003')
    return s, simulate(s, 'periodic'), simulate(s, 'event')


def test_event_triggered_loop_updates_at_most_778_times_per_10000(runs):
    _s, periodic, event = runs
    assert periodic.report()['control']['sent'] == 10001
    c = event.report()['control']
    sent = c['sent']
    assert sent <= 778 * (len(event.t) - 1) / 10000, sent
    # And from below: a trigger that mostly sent heartbeats (20 in 10 s at 0.5 s) or a far quieter
    # rule would pass the bound above; the paper's trigger fires on its rule, about as often.
    assert sent >= 0.75 * 778 and c['heartbeats'] <= 0.05 * sent, c


def test_position_error_after_the_transient_is_under_3_cm_in_both_modes(runs):
    s, periodic, event = runs
    for r in (periodic, event):
        late = r.t >= s.transient_s
        assert np.max(np.abs(r.position[late, 0] - r.reference[late])) < 0.03


def test_no_chattering_after_the_transient(runs):
    # The paper's no-Zeno result, as a sampled loop can show it: once the transient is over the
    # sends thin out (measured: 78 sends after 3 s, gaps of 70 ms or more); a rule that fired on
    # noise or on its own held state would send on consecutive samples here.
    s, _, event = runs
    sent_t = event.t[event.reason[:, 0] != 0]
    late = sent_t[sent_t >= s.transient_s]
    assert 10 <= len(late) <= 200, len(late)
    assert np.min(np.diff(late)) >= 0.02
    assert np.max(np.diff(sent_t)) <= get_scenario('paper003').trigger_params['max_silence_s'] + 1e-9


def test_weights_and_command_change_only_at_events():
    batch, period = 2, 0.001
    ctl = make_inner('aetfc003', PAPER003, period=period, batch=batch)
    meas = perturbed_measurement(batch)
    sp = np.tile([0.05, -0.05, 0.1, 19.6], (batch, 1))
    ctl.reset(meas, sp)
    ctl.update(meas, sp)
    ctl.applied(np.zeros((batch, 4)), np.array([True, False]))
    first = ctl.weights.copy()
    assert np.any(first[0] != 0) and np.all(first[1] == 0)  # row 0 jumped, row 1 held
    for _ in range(5):  # no events: nothing moves
        ctl.update(perturbed_measurement(batch, seed=1), sp)
        ctl.applied(np.zeros((batch, 4)), np.array([False, False]))
    assert np.array_equal(ctl.weights, first)
    # The jump integrates over the whole time since the last event (impulsive update).
    ctl.update(meas, sp)
    jump_after_6 = ctl.candidate[1] - first[1]
    fresh = make_inner('aetfc003', PAPER003, period=period, batch=batch)
    fresh.reset(meas, sp)
    fresh.update(meas, sp)
    assert np.linalg.norm(jump_after_6) > 3 * np.linalg.norm(fresh.candidate[1])


def test_adaptive_trigger_holds_the_terms_of_the_last_send():
    trig = make_trigger('adaptive', {'sigma0': 1e-3, 'sigma1': 1.0, 'sigma2': 0.0, 'max_silence_s': 0.0}, 0.001, 1)
    meas = perturbed_measurement(1)
    sp = np.zeros((1, 4))
    u = np.zeros((1, 4))
    assert trig.decide(0.0, u, u, meas, sp, {'error_sq': np.array([4.0]), 'weights_sq': np.zeros(1)})[0] != 0
    # A state gap of 0.5^2 is below sigma0 + sigma1 * 4 (the error held at the send), whatever now.
    moved = perturbed_measurement(1)
    moved.omega = moved.omega + np.array([[0.5, 0.0, 0.0]])
    assert trig.decide(0.001, u, u, moved, sp, {'error_sq': np.zeros(1), 'weights_sq': np.zeros(1)})[0] == 0
