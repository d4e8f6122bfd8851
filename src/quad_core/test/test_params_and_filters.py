"""Parameter schemas refuse what they should with one line; the shared filters behave as their
equations say (docs/architecture.md, control blocks)."""

from dataclasses import dataclass

import numpy as np
import pytest

from quad_core.filters import AngleFilter, SetpointDerivatives, YawUnwrapper
from quad_core.params import ParameterError, Registry, build, param


@dataclass
class Gains:
    kp: float = param(2.0, 'proportional gain (1/s^2)', 0.0, 100.0)
    axes: tuple = param((1.0, 1.0, 1.0), 'per-axis scale', 0.0, 10.0)
    mode: str = param('fast', 'how', choices=('fast', 'slow'))


def test_build_validates_every_field():
    assert build(Gains, {'kp': 3}).kp == 3.0 and isinstance(build(Gains, {'kp': 3}).kp, float)
    for values, needle in [
        ({'kp': -1.0}, 'x.kp=-1.0 is below its minimum 0'),
        ({'kp': 101.0}, 'above its maximum 100'),
        ({'kp': float('nan')}, 'must be finite'),
        ({'axes': [1.0, 2.0]}, 'x.axes needs 3 values, got 2'),
        ({'mode': 'bogus'}, "x.mode='bogus' is not one of fast, slow"),
        ({'kq': 1.0}, 'unknown parameter x.kq'),
    ]:
        with pytest.raises(ParameterError, match=needle):
            build(Gains, values, prefix='x.')


def test_registry_names_the_known_parts():
    reg = Registry('widget')

    @reg.register
    class Thing:
        name = 'thing'

    assert reg.get_class('thing') is Thing
    with pytest.raises(ParameterError, match="unknown widget 'other' \\(known: thing\\)"):
        reg.get_class('other')


def test_registry_refuses_a_second_part_of_the_same_name_and_loads_an_empty_entry_group():
    reg = Registry('widget', entry_group='quad_cascade.no_such_group')

    @reg.register
    class Thing:
        name = 'thing'

    assert reg.register(Thing) is Thing  # the same class again (a module imported twice): kept

    class Impostor:
        name = 'thing'

    with pytest.raises(ParameterError, match=r"widget 'thing' of .* would shadow the one of "):
        reg.register(Impostor)
    assert reg.get_class('thing') is Thing and list(reg) == ['thing']


def test_yaw_unwrapper_is_continuous_across_pi():
    wrapped = np.angle(np.exp(1j * np.linspace(0, 4 * np.pi, 400)))
    unwrap = YawUnwrapper(np.array([wrapped[0]]))
    out = np.array([unwrap(np.array([y]))[0] for y in wrapped])
    assert np.allclose(out, np.linspace(0, 4 * np.pi, 400), atol=1e-9)
    # The setpoint goes to the branch nearest the unwrapped yaw.
    sp = unwrap.setpoint(np.array([[0.0, 0.0, 0.1, 9.0]]))
    assert sp[0, 2] == pytest.approx(4 * np.pi + 0.1)


def test_setpoint_derivatives_of_a_ramp_and_a_parabola_settle_on_the_truth():
    dt, tau = 0.001, 0.02
    t = np.arange(0, 1.0, dt)
    d = SetpointDerivatives(np.zeros((1, 1)), dt, tau)
    for tk in t[1:]:
        d.update(np.array([[0.5 * 3.0 * tk * tk]]))  # rate 3 t, acceleration 3
    # A first-order filter on the differences lags a ramp by its time constant tau.
    assert d.rate[0, 0] == pytest.approx(3.0 * (t[-1] - tau), rel=0.02)
    assert d.accel[0, 0] == pytest.approx(3.0, rel=1e-3)


def test_angle_filter_follows_exact_rates_without_lag_and_cuts_noise():
    dt, tau = 0.001, 0.05
    n = 2000
    t = np.arange(n) * dt
    truth = 0.3 * np.sin(2 * np.pi * 1.0 * t)
    rate = 0.3 * 2 * np.pi * np.cos(2 * np.pi * t)
    noise = np.random.default_rng(0).normal(0, 0.01, n)
    f = AngleFilter(np.array([[truth[0], 0, 0]]), dt, tau)
    est = []
    for k in range(n):
        est.append(f(np.array([[truth[k] + noise[k], 0, 0]]))[0, 0])
        f.rate = np.array([[rate[k], 0, 0]])
    err = np.array(est) - truth
    assert np.sqrt(np.mean(err[500:] ** 2)) < 0.3 * 0.01  # noise cut by more than 3x
    assert abs(np.mean(err[500:])) < 1e-3  # no lag bias
    passthrough = AngleFilter(np.zeros((1, 3)), dt, 0.0)
    assert np.array_equal(passthrough(np.ones((1, 3))), np.ones((1, 3)))
