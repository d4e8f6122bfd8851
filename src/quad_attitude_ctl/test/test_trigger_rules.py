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
