"""The PD law evaluated ahead under its own held torque (docs/triggers.md, "A PD law that knows
its torque is held"): the gains it amounts to, and what they buy when every torque is held."""

import numpy as np
import pytest
from rigid_attitude import attitude_errors

from quad_attitude_ctl.core.base import make_inner
from quad_attitude_ctl.core.controllers.pd import held_gains
from quad_core.vehicles import PAPER002
from quad_plant.core.dynamics import QuadrotorPlant

SETPOINT = np.array([[0.1, -0.05, 0.3, PAPER002.hover_thrust]])


def test_no_lookahead_is_the_plain_pd():
    assert held_gains(60.0, 12.0, 0.0) == (60.0, 12.0)


@pytest.mark.parametrize('h', [0.01, 0.05, 0.2])
def test_the_gains_are_the_law_at_the_state_predicted_under_the_torque_they_command(h):
    kp, kd = 60.0, 12.0
    gp, gd = held_gains(kp, kd, h)
    for e, w in np.random.default_rng(3).normal(size=(20, 2)):
        a = gp * e - gd * w
        # The angle error falls by w h + a h^2 / 2 and the rate grows by a h while a is held.
        assert np.isclose(a, kp * (e - w * h - 0.5 * a * h * h) - kd * (w + a * h))


def _pd(lookahead_s: float, **gains: float):
    return make_inner('pd', PAPER002, {**gains, 'lookahead_s': lookahead_s}, 0.01)


def test_the_controller_flies_the_gains_of_its_lookahead():
    ahead = _pd(0.05)
    kp_rp, kd_rp = held_gains(60.0, 12.0, 0.05)
    kp_yaw, kd_yaw = held_gains(16.0, 8.0, 0.05)
    plain = _pd(0.0, kp_rp=kp_rp, kd_rp=kd_rp, kp_yaw=kp_yaw, kd_yaw=kd_yaw)
    plant = QuadrotorPlant(PAPER002, dt=1e-3)
    plant.reset([0.0, 0.0, 1.0], yaw=0.2)
    plant.step(5)
    meas = plant.measure()
    assert np.allclose(ahead.update(meas, SETPOINT), plain.update(meas, SETPOINT), rtol=1e-12, atol=1e-15)


def _largest_error_when_every_torque_is_held(lookahead_s: float, hold_s: float, seconds: float = 6.0) -> float:
    """Largest attitude error of the last second, the torque recomputed and sent every hold_s."""
    tail = np.abs(attitude_errors(_pd(lookahead_s), SETPOINT, seconds, hold_s)[-int(1.0 / hold_s) :])
    return float(np.max(tail)) if np.all(np.isfinite(tail)) else np.inf


def test_a_50_ms_lookahead_keeps_the_loop_that_a_200_ms_hold_destabilises():
    # Per axis the held PD is x+ = A x with spectral radius 1.72 at 0.2 s (60 s^-2, 12 s^-1) and
    # 0.63 with the 50 ms lookahead (docs/triggers.md).
    assert _largest_error_when_every_torque_is_held(0.0, 0.2) > 1.0
    assert _largest_error_when_every_torque_is_held(0.05, 0.2) < 1e-3
    assert _largest_error_when_every_torque_is_held(0.05, 0.01) < 1e-3
