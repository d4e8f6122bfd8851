"""Paper 003's attitude law (aetfc003) against eq. 30-37 and the event-time weight jump written
out here (docs/papers.md §4.4), over three samples: an event, a held sample, an event."""

import numpy as np

from quad_attitude_ctl.core.base import make_inner
from quad_core.fuzzy import fuzzy_basis
from quad_core.rotations import body_rates_to_euler_rates, euler_to_quat
from quad_core.state import Measurement
from quad_core.vehicles import PAPER003

PERIOD = 0.001
K3, K4, GAMMA, SIGMA = 8.0, 12.0, 2.0, 0.1
SETPOINT = np.array([[0.05, -0.03, 0.2, 20.0]])  # constant: eta_d' = eta_d'' = 0


def _meas(k: int, euler, omega) -> Measurement:
    zero = np.zeros((1, 3))
    return Measurement(k * PERIOD, zero, zero, euler_to_quat(np.array([euler])), np.array([omega]))


def _by_hand(euler, omega, weights, elapsed):
    """(torque, candidate weights, ||z||^2) of eq. 30-37 with the weight jump over `elapsed`."""
    eta = np.array(euler)
    eta_dot = body_rates_to_euler_rates(eta, np.array(omega))
    z3 = eta - SETPOINT[0, :3]
    z4 = eta_dot + K3 * z3  # eta' - alpha3, alpha3 = -K3 z3
    s = fuzzy_basis(np.stack([eta, eta_dot], axis=-1)[None])[0]  # (3 angles, 5 rules)
    candidate = weights + elapsed * GAMMA * (s * z4[:, None] - SIGMA * weights)
    torque = np.array(PAPER003.inertia[:3]) * (-K4 * z4 - z3 - np.sum(candidate * s, axis=1) - K3 * eta_dot)
    return torque, candidate, float(np.sum(z3**2 + z4**2))


def test_law_and_weight_jumps_follow_the_equations():
    ctl = make_inner('aetfc003', PAPER003, {}, PERIOD)
    samples = [((0.1, -0.05, 0.25), (0.3, -0.2, 0.1)), ((0.12, -0.06, 0.24), (0.2, 0.1, -0.1))]
    samples.append(((0.11, -0.02, 0.22), (-0.1, 0.3, 0.2)))
    ctl.reset(_meas(0, *samples[0]), SETPOINT)
    terms = ctl.trigger_terms()
    assert terms['error_sq'].tolist() == [0.0] and terms['weights_sq'].tolist() == [0.0]
    weights, since = np.zeros((3, 5)), 0.0
    for k, (sent, (euler, omega)) in enumerate(zip((True, False, True), samples)):
        since += PERIOD
        u = ctl.update(_meas(k, euler, omega), SETPOINT)
        torque, candidate, error_sq = _by_hand(euler, omega, weights, since)
        assert np.allclose(u[0, 1:], torque, rtol=1e-9, atol=1e-12), k
        assert u[0, 0] == SETPOINT[0, 3]
        terms = ctl.trigger_terms()
        assert np.isclose(terms['error_sq'][0], error_sq) and np.isclose(terms['weights_sq'][0], np.sum(candidate**2))
        ctl.applied(u, np.array([sent]))
        if sent:  # the weights jump only at an event, over the time since the last one
            weights, since = candidate, 0.0
    assert np.abs(weights).max() > 0  # the law really adapted
