"""Paper 003's position law (afdsc003) against eq. 13-23 written out here (docs/papers.md §4.3),
over a few samples of a moving reference: the virtual control U, the filter, the weights."""

import numpy as np

from quad_core.fuzzy import fuzzy_basis
from quad_core.state import Measurement, RefSample
from quad_core.vehicles import PAPER003
from quad_position_ctl.core.base import make_outer

PERIOD = 0.01
K1, K2, EPS, GAMMA, SIGMA = 2.0, 5.0, 0.05, 5.0, 0.1


def test_virtual_control_filter_and_adaptive_law_follow_the_equations():
    ctl = make_outer('afdsc003', PAPER003, {'max_tilt': 1.5, 'min_thrust_ratio': 0.0}, period=PERIOD)
    level = np.array([[0.0, 0.0, 0.0, 1.0]])
    rng = np.random.default_rng(7)
    weights, alpha_bar = np.zeros((3, 5)), None
    for k in range(4):
        t = k * PERIOD
        ref = RefSample(t, np.array([0.1 * t, 0.2, 1.0 + t]), np.array([0.1, 0.0, 1.0]), np.zeros(3))
        p, v = rng.normal(0, 0.2, 3) + [0.0, 0.2, 1.0], rng.normal(0, 0.3, 3)
        meas = Measurement(t, p[None], v[None], level, np.zeros((1, 3)))
        alpha = -K1 * (p - ref.position) + ref.velocity  # (15)
        if k == 0:
            ctl.reset(meas, ref)
            alpha_bar = alpha.copy()  # alpha_bar(0) = alpha(0)
        rate = (alpha - alpha_bar) / EPS  # (16)
        z1, z2 = p - ref.position, v - alpha_bar  # (13), (20)
        s = fuzzy_basis(v[None, :, None])[0]
        u = -K2 * z2 - z1 - np.sum(weights * s, axis=1) + rate  # (22)
        force = PAPER003.mass * (u + [0.0, 0.0, PAPER003.gravity])
        sp = ctl.update(meas, ref)[0]
        # Thrust is |m (U + g e3)| (eq. 27-29) with no limit active here.
        assert np.isclose(sp[3], np.linalg.norm(force), rtol=1e-9), k
        assert np.isclose(np.sin(sp[0]), (force[0] * np.sin(0.0) - force[1]) / np.linalg.norm(force), rtol=1e-9)
        assert np.isclose(np.tan(sp[1]), force[0] / force[2], rtol=1e-9)
        weights = weights + PERIOD * GAMMA * (s * z2[:, None] - SIGMA * weights)  # (23), Euler
        alpha_bar = alpha_bar + PERIOD * rate
    assert np.allclose(ctl.weights[0], weights, rtol=1e-9, atol=1e-15) and np.abs(weights).max() > 0
