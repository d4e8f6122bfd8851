"""The attitude failsafe's states and the descent it flies (docs/failsafes.md)."""

import dataclasses

import numpy as np
import pytest

from quad_attitude_ctl.core.failsafe import DESCEND, LANDED, NOMINAL, ODOM_LOST, Failsafe, FailsafeParams
from quad_core.rotations import euler_to_quat
from quad_core.state import Measurement
from quad_core.vehicles import PAPER002


def _meas(z=1.0, vz=0.0, yaw=0.3):
    return Measurement(
        0.0,
        np.array([[0.0, 0.0, z]]),
        np.array([[0.0, 0.0, vz]]),
        euler_to_quat(np.array([[0, 0, yaw]])),
        np.zeros((1, 3)),
    )


def test_a_lost_setpoint_descends_after_its_timeout_lands_and_recovers_only_after_the_hysteresis():
    fs = Failsafe(FailsafeParams(), PAPER002)
    p = fs.p
    assert fs.update(0.49, setpoint_t=0.0, odom_t=0.49, meas=_meas()) is None
    assert fs.update(0.51, setpoint_t=0.0, odom_t=0.51, meas=_meas()) == DESCEND
    assert fs.yaw_hold == pytest.approx(0.3)
    assert fs.update(1.0, 0.0, 1.0, _meas(z=0.5, vz=-0.5)) is None
    assert fs.update(3.0, 0.0, 3.0, _meas(z=0.01, vz=-0.05)) == LANDED
    # Setpoints back: still landed until they have been fresh for recovery_s.
    assert fs.update(4.0, 4.0, 4.0, _meas(z=0.0)) is None
    assert fs.update(4.0 + p.recovery_s - 0.01, 4.0 + p.recovery_s - 0.01, 4.19, _meas(z=0.0)) is None
    assert fs.update(4.0 + p.recovery_s, 4.0 + p.recovery_s, 4.2, _meas(z=0.0)) == NOMINAL
    assert fs.transitions == {NOMINAL: 1, DESCEND: 1, LANDED: 1, ODOM_LOST: 0}


def test_lost_odometry_sinks_open_loop_then_idles_and_hands_back_to_the_descent():
    fs = Failsafe(FailsafeParams(), PAPER002)
    assert fs.update(0.3, setpoint_t=0.3, odom_t=0.0, meas=_meas()) == ODOM_LOST
    u = fs.open_loop_command(0.3 + 1.0)
    assert u[0, 0] == pytest.approx(0.9 * PAPER002.hover_thrust) and np.all(u[0, 1:] == 0)
    assert np.all(fs.open_loop_command(0.3 + fs.p.odom_lost_idle_s) == 0)
    # Odometry back but no setpoint: descend; with setpoints fresh: nominal.
    assert fs.update(1.0, setpoint_t=0.0, odom_t=1.0, meas=_meas()) == DESCEND
    fs2 = Failsafe(FailsafeParams(), PAPER002)
    fs2.update(0.3, 0.3, 0.0, _meas())
    assert fs2.update(1.0, 1.0, 1.0, _meas()) == NOMINAL
    # Odometry back while resting on the ground without setpoints: landed, no descent.
    fs3 = Failsafe(FailsafeParams(), PAPER002)
    fs3.update(0.3, 0.0, 0.0, _meas(z=0.0))
    assert fs3.update(0.4, 0.0, 0.4, _meas(z=0.0)) == LANDED


def test_zero_timeouts_never_engage():
    fs = Failsafe(FailsafeParams(setpoint_timeout_s=0.0, odom_timeout_s=0.0), PAPER002)
    assert fs.update(100.0, 0.0, 0.0, _meas()) is None and fs.state == NOMINAL


def test_the_descent_thrust_brakes_a_fall_and_starts_a_sink():
    fs = Failsafe(FailsafeParams(), PAPER002)
    hover = PAPER002.hover_thrust
    assert fs.descent_setpoint(_meas(vz=-2.0))[0, 3] > hover
    assert fs.descent_setpoint(_meas(vz=0.0))[0, 3] < hover
    assert fs.descent_setpoint(_meas(vz=-fs.p.descent_speed_m_s))[0, 3] == pytest.approx(hover)
    assert np.all(fs.descent_setpoint(_meas())[0, :2] == 0.0)


def test_failsafe_params_refuse_negative_timeouts():
    from quad_core.params import ParameterError, build

    with pytest.raises(ParameterError, match='setpoint_timeout_s'):
        build(FailsafeParams, {'setpoint_timeout_s': -1.0}, 'failsafe.')
    assert dataclasses.asdict(build(FailsafeParams, {}))['descent_speed_m_s'] == 0.5
