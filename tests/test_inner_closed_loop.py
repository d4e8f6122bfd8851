"""Every inner controller holding a tilted attitude on the rigid-body plant (torques applied as
commanded, no drag) against a constant body torque: the steady state each law must reach,
derived by hand. At rest the body torque balances directly: a PD on the angles settles at
e = tau_d / (I kp); a law with integral or robust action removes the error."""

import numpy as np
import pytest
from rigid_attitude import attitude_errors

from quad_attitude_ctl.core.base import make_inner
from quad_core.vehicles import PAPER002
from quad_plant.core.disturbances import DisturbanceParams

TORQUE = np.array([0.002, -0.003, 0.001])  # N m, body frame, from t = 0
SETPOINT = np.array([[0.1, -0.05, 0.3, PAPER002.hover_thrust]])
PERIOD = 0.01
INERTIA = np.array(PAPER002.inertia[:3])


def _fly(name: str, seconds: float = 20.0) -> np.ndarray:
    """Attitude errors (N, 3) while holding SETPOINT from level flight at yaw 0.2."""
    torque = DisturbanceParams(step_torque=tuple(TORQUE), step_torque_time=0.0)
    return attitude_errors(make_inner(name, PAPER002, {}, PERIOD), SETPOINT, seconds, PERIOD, torque)


def _settled(errors: np.ndarray) -> np.ndarray:
    last = errors[-int(2 / PERIOD) :]
    assert np.all(np.ptp(last, axis=0) < 1e-4), np.ptp(last, axis=0)
    return last[-1]


def test_pd_settles_where_its_angle_gain_balances_the_torque():
    p = make_inner('pd', PAPER002).p
    expected = TORQUE / (INERTIA * np.array([p.kp_rp, p.kp_rp, p.kp_yaw]))
    assert np.allclose(_settled(_fly('pd')), expected, rtol=0.01)


def test_paper002_nominal_settles_at_tau_over_i_k1_and_the_robust_filter_removes_it():
    # tau = I b u with u = -k1 e / b (eq. 7, u^RC = 0): e = tau_d / (I k1).
    p = make_inner('rct002_nominal', PAPER002).p
    expected = TORQUE / (INERTIA * np.array(p.k1))
    assert np.allclose(_settled(_fly('rct002_nominal')), expected, rtol=0.01)
    assert np.all(np.abs(_settled(_fly('rct002'))) < 1e-5)


@pytest.mark.parametrize('name, bound', [('hinf001', 1e-5), ('rise000', 1e-4)])
def test_integral_action_removes_the_error(name, bound):
    # Measured: hinf001 below 1e-6 rad, rise000 (its sign term chatters a little) 2e-5 rad;
    # the PD's static error is 1e-3 rad.
    last = _fly(name)[-int(2 / PERIOD) :]
    assert np.all(np.abs(last) < bound), np.abs(last).max(axis=0)


def test_adaptive_fuzzy_keeps_the_error_below_the_pd_static_error():
    # No integrator; the adaptive weights absorb most of the torque: measured 5e-4, 8e-4 and
    # 2e-4 rad against the PD's 1.1e-3, 1.7e-3 and 1.3e-3.
    e = _settled(_fly('aetfc003'))
    assert np.all(np.abs(e) < 0.75 * np.abs(TORQUE / (INERTIA * np.array([60.0, 60.0, 16.0])))), e
