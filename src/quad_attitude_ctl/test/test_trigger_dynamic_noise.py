"""The dynamic and noise-aware triggers at their equations (docs/triggers.md), written out here
sample by sample, and the behaviour each is for: the dynamic rule rides out a short violation
that the static rule sends on, the noise-aware rule stays quiet on noise that the fixed band of
`relative` fires on."""

import numpy as np
import pytest

from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, NONE, make_trigger
from quad_core.state import Measurement

PERIOD = 0.01
QUAT = np.array([[0.0, 0.0, 0.0, 1.0]])
ZERO = np.zeros((1, 3))
SETPOINT = np.array([[0.0, 0.0, 0.0, 15.0]])


def _drive(trigger, signal: np.ndarray) -> np.ndarray:
    reasons, held = [], np.zeros((1, 4))
    for k, u in enumerate(signal):
        meas = Measurement(k * PERIOD, ZERO, ZERO, QUAT, ZERO)
        reason = trigger.decide(k * PERIOD, u[None, :], held, meas, SETPOINT)[0]
        if reason != NONE:
            held = u[None, :]
        reasons.append(reason)
    return np.array(reasons)


def _dynamic_by_hand(signal, margin, theta, beta, eta0):
    """eta_k + theta m_k < 0 sends; eta_k+1 = max(0, eta_k + T (m_k - beta eta_k)); no timing bounds."""
    eta, held, out = eta0, None, []
    for u in signal:
        if held is None:  # the first sample sends; eta starts counting after it
            out.append(True)
            held = u
            continue
        m = 1.0 - np.max(np.abs(u - held) / margin)
        fire = eta + theta * m < 0
        eta = max(0.0, eta + PERIOD * (m - beta * eta))
        if fire:
            held = u
        out.append(fire)
    return np.array(out)


def test_dynamic_rule_sends_where_its_equation_says():
    rng = np.random.default_rng(3)
    signal = np.c_[15 + np.cumsum(rng.normal(0, 0.05, 600)), np.cumsum(rng.normal(0, 0.004, (600, 3)), axis=0)]
    values = {
        'margin_thrust': 0.25,
        'margin_torque': 0.02,
        'theta': 0.5,
        'beta': 3.0,
        'eta0': 0.1,
        'min_inter_event_s': 0.0,
        'max_silence_s': 0.0,
    }
    reasons = _drive(make_trigger('dynamic', values, PERIOD), signal)
    expected = _dynamic_by_hand(signal, np.array([0.25, 0.02, 0.02, 0.02]), 0.5, 3.0, 0.1)
    assert 20 < np.sum(expected) < 500  # the walk crosses the band many times, not at every sample
    np.testing.assert_array_equal(reasons != NONE, expected)


def test_dynamic_rule_rides_out_a_short_violation_the_static_rule_sends_on():
    # 1 s quiet (eta banks 1 - e^-1 = 0.63), then a 3-sample torque blip of twice the margin, then quiet.
    signal = np.tile([15.0, 0.0, 0.0, 0.0], (200, 1))
    signal[100:103, 1] = 0.04
    common = {'delta': 0.0, 'margin_thrust': 0.25, 'margin_torque': 0.02, 'max_silence_s': 0.0}
    static = _drive(make_trigger('relative', common, PERIOD), signal)
    dynamic = _drive(make_trigger('dynamic', {**common, 'theta': 0.3, 'beta': 1.0}, PERIOD), signal)
    assert np.nonzero(static)[0].tolist() == [0, 100, 103]  # onto the blip and back
    assert np.nonzero(dynamic)[0].tolist() == [0]
    # A lasting step drains eta by about T (1 + eta) per sample: sent once eta < theta, ~23 samples on.
    signal[100:, 1] = 0.04
    late = _drive(make_trigger('dynamic', {**common, 'theta': 0.3, 'beta': 1.0}, PERIOD), signal)
    sends = np.nonzero(late)[0].tolist()
    assert sends[0] == 0 and len(sends) == 2 and 115 < sends[1] < 135


def test_dynamic_rule_with_fast_forgetting_is_the_static_rule():
    rng = np.random.default_rng(5)
    signal = np.c_[15 + rng.normal(0, 0.2, 500), rng.normal(0, 0.015, (500, 3))]
    common = {
        'delta': 0.0,
        'margin_thrust': 0.25,
        'margin_torque': 0.02,
        'min_inter_event_s': 0.02,
        'max_silence_s': 0.3,
    }
    static = _drive(make_trigger('relative', common, PERIOD), signal)
    # beta = 1/T empties eta at every sample, so only the margin now decides.
    dynamic = _drive(make_trigger('dynamic', {**common, 'beta': 1.0 / PERIOD, 'theta': 1.0}, PERIOD), signal)
    np.testing.assert_array_equal(static, dynamic)


def test_noise_aware_band_follows_the_measured_noise():
    rng = np.random.default_rng(7)
    std = np.array([0.3, 0.01, 0.02, 0.005])
    signal = np.array([15.0, 0.0, 0.0, 0.0]) + rng.normal(0, 1, (3000, 4)) * std
    trig = make_trigger(
        'noise_aware',
        {'margin_thrust': 0.0, 'margin_torque': 0.0, 'k_sigma': 3.0, 'tau_noise_s': 1.0, 'max_silence_s': 0.0},
        PERIOD,
    )
    _drive(trig, signal)
    # The estimate of var(u_k - u_k-1) / 2 is the noise variance: within 15 % after 30 time constants.
    np.testing.assert_allclose(np.sqrt(trig.noise_var[0]), std, rtol=0.15)
    np.testing.assert_allclose(trig.band()[0], 3.0 * np.sqrt(2.0) * np.sqrt(trig.noise_var[0]))


def test_noise_aware_stays_quiet_on_noise_and_sends_on_a_real_change():
    rng = np.random.default_rng(11)
    std = np.array([0.05, 0.004, 0.004, 0.002])
    signal = np.array([15.0, 0.0, 0.0, 0.0]) + rng.normal(0, 1, (2000, 4)) * std
    signal[1500:, 1] += 0.05  # a real torque change of 12 noise std at 15 s
    fixed = {'delta': 0.0, 'margin_thrust': 0.1, 'margin_torque': 0.005, 'max_silence_s': 0.0}
    relative = _drive(make_trigger('relative', fixed, PERIOD), signal)
    aware = _drive(
        make_trigger(
            'noise_aware', {'margin_thrust': 0.0, 'margin_torque': 0.0, 'k_sigma': 4.0, 'max_silence_s': 0.0}, PERIOD
        ),
        signal,
    )
    settled = slice(500, 1500)  # after five noise time constants, before the change
    assert np.sum(relative[settled] != NONE) > 200  # a band of 1.25 std fires all the time
    assert np.sum(aware[settled] != NONE) <= 10
    assert np.any(aware[1500:1503] == EVENT)


@pytest.mark.parametrize('name', ['dynamic', 'noise_aware'])
def test_timing_bounds_hold_for_the_new_rules(name):
    rng = np.random.default_rng(0)
    noisy = np.c_[15 + rng.normal(0, 1, 1000), rng.normal(0, 0.1, (1000, 3))]
    trig = make_trigger(name, {'min_inter_event_s': 0.05, 'max_silence_s': 0.3}, PERIOD)
    times = np.nonzero(_drive(trig, noisy))[0] * PERIOD
    assert np.min(np.diff(times)) >= 0.05 - 1e-9
    quiet = np.tile([15.0, 0.0, 0.0, 0.0], (1000, 1))
    reasons = _drive(make_trigger(name, {'min_inter_event_s': 0.02, 'max_silence_s': 0.25}, PERIOD), quiet)
    assert reasons[0] == EVENT and np.all(reasons[1:][reasons[1:] != NONE] == HEARTBEAT)
    assert np.max(np.diff(np.nonzero(reasons)[0] * PERIOD)) <= 0.25 + 1e-9
