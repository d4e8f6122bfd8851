"""Paper 002's nominal-only attitude law (rct002_nominal) against its equation written out here
(docs/papers.md §3.3, eq. 7 with u^RC = 0), and the robust compensator's departure from it."""

import numpy as np

from quad_attitude_ctl.core.base import make_inner
from quad_core.rotations import body_rates_to_euler_rates, euler_to_quat
from quad_core.state import Measurement
from quad_core.vehicles import PAPER002

PERIOD = 0.01
K1, K2 = np.array([6.0, 6.0, 4.0]), np.array([2.0, 2.0, 2.0])


def _measurement(k: int, euler, omega) -> Measurement:
    zero = np.zeros((1, 3))
    return Measurement(k * PERIOD, zero, zero, euler_to_quat(np.array([euler])), np.array([omega]))


def _fly(name: str, steps: int = 60):
    ctl = make_inner(name, PAPER002, {}, PERIOD)
    setpoint = np.array([[0.05, -0.1, 0.3, 15.0]])  # held constant: r_dot = r_ddot = 0
    rng = np.random.default_rng(1)
    euler, omega = np.array([0.1, 0.05, 0.2]), np.array([0.3, -0.2, 0.1])
    ctl.reset(_measurement(0, euler, omega), setpoint)
    out = []
    for k in range(steps):
        if k:  # the first sample at the reset state
            euler = euler + rng.normal(0, 0.01, 3)
            omega = omega + rng.normal(0, 0.05, 3)
        meas = _measurement(k, euler, omega)
        u = ctl.update(meas, setpoint)
        ctl.applied(u, np.ones(1, bool))
        rates = body_rates_to_euler_rates(np.array(euler), np.array(omega))
        expected_tau = -np.array(PAPER002.inertia[:3]) * (K1 * (euler - setpoint[0, :3]) + K2 * rates)
        out.append((u[0].copy(), expected_tau))
    return out


def test_nominal_law_is_the_pd_of_eq_7_scaled_by_the_inertia():
    # With a constant setpoint tau_i = I_i b_i u_i^N = -I_i (k_i1 e_i + k_i2 e_i_dot).
    for u, expected_tau in _fly('rct002_nominal'):
        assert u[0] == 15.0  # thrust passes through
        assert np.allclose(u[1:], expected_tau, rtol=1e-9, atol=1e-12)


def test_robust_compensator_starts_silent_and_then_adds_its_own_term():
    robust = _fly('rct002')
    # Filter reset to steady state: its output is 0 at the first sample, so it equals the PD.
    assert np.allclose(robust[0][0][1:], robust[0][1], rtol=1e-9)
    # Then it reacts to the mismatch between the applied input and the measured motion.
    departure = max(np.max(np.abs(u[1:] - tau)) for u, tau in robust[10:])
    assert departure > 1e-3 * max(np.max(np.abs(tau)) for _, tau in robust)
