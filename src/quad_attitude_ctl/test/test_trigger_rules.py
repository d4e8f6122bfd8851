"""Trigger rules alone: the timing bounds hold and each rule fires exactly at its threshold
(docs/triggers.md)."""

import numpy as np
import pytest

from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, make_trigger
from quad_core.state import Measurement

PERIOD = 0.01


def _drive(trigger, signal: np.ndarray, states: np.ndarray | None = None) -> np.ndarray:
    quat = np.array([[0.0, 0.0, 0.0, 1.0]])
    zero = np.zeros((1, 3))
    reasons = []
    held = np.zeros((1, 4))
    for k, u in enumerate(signal):
        omega = zero if states is None else states[k : k + 1]
        meas = Measurement(k * PERIOD, zero, zero, quat, omega)
        reason = trigger.decide(k * PERIOD, u[None, :], held, meas, np.array([[0.0, 0.0, 0.0, 15.0]]))[0]
        if reason:
            held = u[None, :]
        reasons.append(reason)
    return np.array(reasons)


@pytest.mark.parametrize(
    'name,values',
    [
        ('relative', {'delta': 0.0, 'margin_thrust': 0.01, 'margin_torque': 1e-4}),
        ('state_error', {'sigma0': 1e-6}),
    ],
)
def test_minimum_inter_event_time_holds_under_a_signal_that_always_fires(name, values):
    rng = np.random.default_rng(0)
    signal = np.c_[15 + rng.normal(0, 1, 1000), rng.normal(0, 0.1, (1000, 3))]
    states = rng.normal(0, 1, (1000, 3))
    trig = make_trigger(name, {**values, 'min_inter_event_s': 0.05, 'max_silence_s': 0.3}, PERIOD)
    reasons = _drive(trig, signal, states)
    times = np.nonzero(reasons)[0] * PERIOD
    assert np.min(np.diff(times)) >= 0.05 - 1e-9
    assert np.sum(reasons == HEARTBEAT) == 0  # it always fires: never silent long enough
    assert np.sum(reasons == EVENT) == pytest.approx(1000 * PERIOD / 0.05, abs=1)


@pytest.mark.parametrize('name', ['relative', 'state_error'])
def test_maximum_silence_sends_heartbeats_when_nothing_changes(name):
    signal = np.tile([15.0, 0.0, 0.0, 0.0], (1000, 1))
    trig = make_trigger(name, {'min_inter_event_s': 0.02, 'max_silence_s': 0.25}, PERIOD)
    reasons = _drive(trig, signal)
    times = np.nonzero(reasons)[0] * PERIOD
    assert reasons[0] == EVENT
    assert np.all(reasons[1:][reasons[1:] != 0] == HEARTBEAT)
    assert np.max(np.diff(times)) <= 0.25 + 1e-9
    assert np.min(np.diff(times)) >= 0.25 - PERIOD


@pytest.mark.parametrize(
    'change,fires',
    [
        ([2.0, 0, 0, 0], False),  # |17 - 15| = 2.0 < 0.1 * 17 + 0.5 = 2.2
        ([2.5, 0, 0, 0], True),  # 2.5 >= 0.1 * 17.5 + 0.5 = 2.25
        ([0, 0.022, 0, 0], False),  # 0.022 < 0.1 * 0.022 + 0.02 = 0.0222
        ([0, 0, -0.025, 0], True),  # 0.025 >= 0.0225
        ([0, 0, 0, 0.03], True),
    ],
)
def test_relative_rule_fires_exactly_at_its_threshold(change, fires):
    trig = make_trigger(
        'relative', {'delta': 0.1, 'margin_thrust': 0.5, 'margin_torque': 0.02, 'max_silence_s': 0.0}, PERIOD
    )
    base = np.array([15.0, 0.0, 0.0, 0.0])
    reasons = _drive(trig, np.array([base, base + change]))
    assert reasons.tolist() == [EVENT, EVENT if fires else 0]


def _sample(k: int, roll: float, rate: float) -> Measurement:
    zero = np.zeros((1, 3))
    quat = np.array([[np.sin(roll / 2), 0.0, 0.0, np.cos(roll / 2)]])
    return Measurement(k * PERIOD, zero, zero, quat, np.array([[rate, 0.0, 0.0]]))


@pytest.mark.parametrize(
    'sigma1,setpoint_roll,fires',
    [
        (0.5, 0.0, True),  # gap 4e-4 + 1e-4 = 5e-4 >= 1e-4 + 0.5 * 4e-4 = 3e-4
        (1.0, 0.0, True),  # 5e-4 >= 1e-4 + 4e-4: exactly at the threshold fires
        (1.5, 0.0, False),  # 5e-4 < 1e-4 + 6e-4
        (1.5, 0.02, True),  # the error is now 0: 5e-4 >= 1e-4
    ],
)
def test_state_error_rule_weighs_the_squared_tracking_error_by_sigma1(sigma1, setpoint_roll, fires):
    trig = make_trigger('state_error', {'sigma0': 1e-4, 'sigma1': sigma1, 'max_silence_s': 0.0}, PERIOD)
    held, u = np.zeros((1, 4)), np.zeros((1, 4))
    assert trig.decide(0.0, u, held, _sample(0, 0.0, 0.0), np.zeros((1, 4)))[0] == EVENT
    setpoint = np.array([[setpoint_roll, 0.0, 0.0, 0.0]])
    # x moved by (0.02 rad, 0.01 rad/s) from the last send: ||x - x_held||^2 = 5e-4.
    assert trig.decide(PERIOD, u, held, _sample(1, 0.02, 0.01), setpoint)[0] == (EVENT if fires else 0)


def test_adaptive_rule_weighs_the_terms_held_at_the_last_send_by_sigma1_and_sigma2():
    trig = make_trigger('adaptive', {'sigma0': 1e-4, 'sigma1': 0.1, 'sigma2': 0.01, 'max_silence_s': 0.0}, PERIOD)
    held, u, sp = np.zeros((1, 4)), np.zeros((1, 4)), np.zeros((1, 4))

    def terms(error_sq, weights_sq):
        return {'error_sq': np.array([error_sq]), 'weights_sq': np.array([weights_sq])}

    # Sent at t = 0 holding ||z||^2 = 2e-3 and ||Theta||^2 = 0.03: threshold 1e-4 + 2e-4 + 3e-4 = 6e-4.
    assert trig.decide(0.0, u, held, _sample(0, 0.0, 0.0), sp, terms(2e-3, 0.03))[0] == EVENT
    # Gap 5e-4 < 6e-4; the current terms (zero) do not matter, only the held ones.
    assert trig.decide(PERIOD, u, held, _sample(1, 0.02, 0.01), sp, terms(0.0, 0.0))[0] == 0
    # Gap 6.4e-4 >= 6e-4: fires, and holds this sample's terms (zero) for the next decision.
    assert trig.decide(2 * PERIOD, u, held, _sample(2, 0.02, 0.0152), sp, terms(0.0, 0.0))[0] == EVENT
    assert trig.held_terms['error_sq'][0] == 0.0 and trig.held_terms['weights_sq'][0] == 0.0
    # Now the threshold is sigma0 alone: a gap of 1.1e-4 from the new held state fires.
    assert trig.decide(3 * PERIOD, u, held, _sample(3, 0.02, 0.0152 + 0.0105), sp, terms(0.0, 0.0))[0] == EVENT


def test_adaptive_weights_without_controller_terms_use_the_setpoint_error():
    trig = make_trigger('adaptive', {'sigma0': 1e-4, 'sigma1': 1.0, 'max_silence_s': 0.0}, PERIOD)
    held, u = np.zeros((1, 4)), np.zeros((1, 4))
    # First send with roll error 0.03 (setpoint 0.03 away): held ||z||^2 = 9e-4, threshold 1e-3.
    assert trig.decide(0.0, u, held, _sample(0, 0.0, 0.0), np.array([[0.03, 0, 0, 0]]))[0] == EVENT
    assert trig.decide(PERIOD, u, held, _sample(1, 0.0, 0.03), np.zeros((1, 4)))[0] == 0  # 9e-4 < 1e-3
    assert trig.decide(2 * PERIOD, u, held, _sample(2, 0.0, 0.032), np.zeros((1, 4)))[0] == EVENT


def test_periodic_sends_every_sample_whatever_the_signal():
    trig = make_trigger('periodic', {}, PERIOD)
    signal = np.tile([15.0, 0.0, 0.0, 0.0], (50, 1))
    assert np.all(_drive(trig, signal) == EVENT)


def test_relative_rule_fires_at_exact_equality():
    # |15.5 - 15| = 0.5 = 0 * 15.5 + 0.5: the threshold itself fires (>=, docs/triggers.md).
    trig = make_trigger('relative', {'delta': 0.0, 'margin_thrust': 0.5, 'max_silence_s': 0.0}, PERIOD)
    reasons = _drive(trig, np.array([[15.0, 0, 0, 0], [15.5, 0, 0, 0]]))
    assert reasons.tolist() == [EVENT, EVENT]


@pytest.mark.parametrize(
    'name,values',
    [
        ('relative', {'delta': 0.0, 'margin_thrust': 0.5, 'margin_torque': 0.01}),
        ('state_error', {'sigma0': 1e-4, 'sigma1': 0.5}),
        ('adaptive', {'sigma0': 1e-4, 'sigma1': 0.5, 'sigma2': 0.1}),
        ('periodic', {}),
    ],
)
def test_rows_of_a_batch_decide_alone(name, values):
    # Three vehicles in one batch: only row 1 moves, so only row 1 may fire (periodic: all).
    trig = make_trigger(name, {**values, 'max_silence_s': 0.0} if name != 'periodic' else {}, PERIOD, batch=3)
    zero = np.zeros((3, 3))
    level = np.tile([0.0, 0.0, 0.0, 1.0], (3, 1))
    u = np.tile([15.0, 0.0, 0.0, 0.0], (3, 1))
    sp = np.zeros((3, 4))
    trig.decide(0.0, u, u.copy(), Measurement(0.0, zero, zero, level, zero), sp)
    omega = zero.copy()
    omega[1] = [0.05, 0.0, 0.0]
    moved_u = u.copy()
    moved_u[1, 0] = 16.0
    fires = trig.fires(moved_u, u, np.concatenate([zero, omega], axis=1), zero)
    assert fires.shape == (3,) and fires.dtype == bool  # one yes or no per row
    expected = [True, True, True] if name == 'periodic' else [False, True, False]
    reasons = trig.decide(PERIOD, moved_u, u, Measurement(PERIOD, zero, zero, level, omega), sp)
    assert (reasons != 0).tolist() == expected and fires.tolist() == expected
