"""The low-passed trigger at its equations (docs/triggers.md, "lowpass"), written out here sample
by sample, and what it is for: on a noisy command it sends a fraction of what the same band on
the raw command sends, it holds the filtered command (not a noise sample), and a real change
still goes out within a few samples."""

import math

import numpy as np
import pytest

from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, NONE, make_trigger
from quad_core.state import Measurement

PERIOD = 0.01
QUAT = np.array([[0.0, 0.0, 0.0, 1.0]])
ZERO = np.zeros((1, 3))
SETPOINT = np.array([[0.0, 0.0, 0.0, 15.0]])


def _drive(trigger, signal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The inner loop's order (inner_loop.py): transmitted, decide, hold what was judged."""
    reasons, held, holds = [], np.zeros((1, 4)), []
    for k, u in enumerate(signal):
        v = trigger.transmitted(u[None, :])
        meas = Measurement(k * PERIOD, ZERO, ZERO, QUAT, ZERO)
        reason = trigger.decide(k * PERIOD, v, held, meas, SETPOINT)[0]
        if reason != NONE:
            held = v.copy()
        reasons.append(reason)
        holds.append(held[0])
    return np.array(reasons), np.array(holds)


def test_the_transmitted_command_is_the_first_order_lowpass_of_the_command():
    tau = 0.04
    trig = make_trigger('lowpass', {'tau_s': tau}, PERIOD)
    a = 1.0 - math.exp(-PERIOD / tau)  # 0.2212
    step = np.array([[15.0, 0.0, 0.0, 0.0]])
    assert np.array_equal(trig.transmitted(step), step)  # v_0 = u_0
    target = np.array([[16.0, 0.1, -0.1, 0.0]])
    for k in range(1, 6):
        v = trig.transmitted(target)
        np.testing.assert_allclose(v, target + (step - target) * (1 - a) ** k, rtol=0, atol=1e-12)
    trig.reset()  # a restart starts the filter again from the next command
    assert np.array_equal(trig.transmitted(step), step)


@pytest.mark.parametrize('theta,beta', [(1.0, 1.0 / PERIOD), (0.3, 5.0)])
def test_tau_zero_is_the_dynamic_rule(theta, beta):
    rng = np.random.default_rng(3)
    signal = np.array([15.0, 0.0, 0.0, 0.0]) + rng.normal(0, 1, (500, 4)) * [0.2, 0.01, 0.01, 0.01]
    band = {'delta': 0.0, 'margin_thrust': 0.25, 'margin_torque': 0.01, 'min_inter_event_s': 0.0, 'max_silence_s': 0.3}
    rule = {**band, 'theta': theta, 'beta': beta}
    dynamic, _ = _drive(make_trigger('dynamic', rule, PERIOD), signal)
    lowpass, _ = _drive(make_trigger('lowpass', {**rule, 'tau_s': 0.0}, PERIOD), signal)
    np.testing.assert_array_equal(dynamic, lowpass)
    if beta == 1.0 / PERIOD:  # eta emptied at every sample: the relative rule
        relative, _ = _drive(make_trigger('relative', band, PERIOD), signal)
        np.testing.assert_array_equal(relative, lowpass)


def test_on_a_noisy_command_it_sends_rarely_holds_the_mean_and_still_sends_a_real_change():
    rng = np.random.default_rng(11)
    std = np.array([0.1, 0.01, 0.01, 0.005])
    mean = np.array([15.0, 0.02, -0.01, 0.0])
    signal = mean + rng.normal(0, 1, (2000, 4)) * std
    signal[1500:, 1] += 0.1  # a real torque change of 10 noise std at 15 s
    band = {'delta': 0.0, 'margin_thrust': 0.25, 'margin_torque': 0.015, 'min_inter_event_s': 0.0}
    band['max_silence_s'] = 0.0
    raw, raw_held = _drive(make_trigger('relative', band, PERIOD), signal)
    static = {'theta': 1.0, 'beta': 1.0 / PERIOD}  # eta emptied each sample: the filter alone differs
    low, low_held = _drive(make_trigger('lowpass', {**band, **static, 'tau_s': 0.05}, PERIOD), signal)
    quiet = slice(100, 1500)
    # A band of 1.5 noise std on the raw torque fires on a large share of the samples; the
    # filter (std sqrt(a / (2 - a)) = 0.31 of the raw) leaves it nearly silent.
    assert np.sum(raw[quiet] != NONE) > 150
    assert np.sum(low[quiet] != NONE) <= 15
    # What the actuator holds: a noise sample for the raw rule, the mean within the band here.
    assert np.max(np.abs(low_held[quiet, 1] - mean[1])) < 0.015 + 3 * 0.31 * std[1]
    assert np.std(raw_held[quiet, 1] - mean[1]) > 0.8 * std[1]
    # The step: the filter crosses 0.015 N m of a 0.1 N m step after ln(1/0.85) / a ~ 1 sample.
    assert np.any(low[1500:1505] == EVENT)
    assert abs(low_held[-1, 1] - (mean[1] + 0.1)) < 0.015 + 3 * 0.31 * std[1]


def test_a_live_tau_takes_effect_at_the_next_sample():
    import dataclasses

    trig = make_trigger('lowpass', {'tau_s': 0.04}, PERIOD)
    trig.transmitted(np.zeros((1, 4)))
    trig.retune(dataclasses.replace(trig.p, tau_s=0.0))
    one = np.ones((1, 4))
    assert np.array_equal(trig.transmitted(one), one)  # no filter: the command itself


@pytest.mark.parametrize('tau', [0.0, 0.04])
def test_timing_bounds_hold_on_the_lowpassed_command(tau):
    rng = np.random.default_rng(0)
    noisy = np.c_[15 + rng.normal(0, 1, 1000), rng.normal(0, 0.1, (1000, 3))]
    trig = make_trigger('lowpass', {'tau_s': tau, 'min_inter_event_s': 0.05, 'max_silence_s': 0.3}, PERIOD)
    times = np.nonzero(_drive(trig, noisy)[0])[0] * PERIOD
    assert np.min(np.diff(times)) >= 0.05 - 1e-9
    quiet = np.tile([15.0, 0.0, 0.0, 0.0], (1000, 1))
    reasons, _ = _drive(make_trigger('lowpass', {'tau_s': tau, 'max_silence_s': 0.25}, PERIOD), quiet)
    assert reasons[0] == EVENT and np.all(reasons[1:][reasons[1:] != NONE] == HEARTBEAT)
    assert np.max(np.diff(np.nonzero(reasons)[0] * PERIOD)) <= 0.25 + 1e-9


def test_a_steady_command_arrives_exactly():
    # Zero thrust on the ground must reach the motors as zero, not as a tail of 1e-60 N.
    trig = make_trigger('lowpass', {'tau_s': 0.04}, PERIOD)
    trig.transmitted(np.array([[15.0, 0.01, 0.0, 0.0]]))
    zero = np.zeros((1, 4))
    out = [trig.transmitted(zero) for _ in range(200)]
    assert np.array_equal(out[-1], zero)
    first_exact = next(k for k, v in enumerate(out) if np.array_equal(v, zero))
    # 15 N (1 - a)^k <= 1e-9 N first at k = ln(1.5e10) / -ln(1 - a) = 94 samples; not before.
    assert first_exact == math.ceil(math.log(15.0 / 1e-9) / -math.log(math.exp(-PERIOD / 0.04))) - 1
