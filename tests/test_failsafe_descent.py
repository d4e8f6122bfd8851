"""The attitude failsafe's descent flown closed loop with the plant and its ground, headless
(docs/failsafes.md): it lands softly."""

import numpy as np
import pytest

from quad_attitude_ctl.core.base import make_inner
from quad_attitude_ctl.core.failsafe import DESCEND, LANDED, Failsafe, FailsafeParams
from quad_core.rotations import euler_to_quat
from quad_core.state import Measurement
from quad_core.vehicles import PAPER002
from quad_plant.core.dynamics import QuadrotorPlant
from quad_plant.core.ground import GroundParams


def _meas(z, yaw):
    return Measurement(
        0.0, np.array([[0.0, 0.0, z]]), np.zeros((1, 3)), euler_to_quat(np.array([[0, 0, yaw]])), np.zeros((1, 3))
    )


@pytest.mark.parametrize('height', [1.0, 3.0])
def test_the_descent_flown_by_the_pd_attitude_loop_lands_softly(height):
    """Closed loop, headless: 100 Hz PD attitude loop, 1 kHz plant with the ground, the setpoint
    gone at t = 0: the vehicle lands within height / descent speed + 2 s, softer than a crash."""
    params = FailsafeParams()
    fs = Failsafe(params, PAPER002)
    fs.enter(DESCEND, 0.0, _meas(height, 0.3))
    plant = QuadrotorPlant(PAPER002, dt=1e-3, ground=GroundParams())
    plant.reset(np.array([0.0, 0.0, height]), yaw=0.3)
    ctl = make_inner('pd', PAPER002, period=0.01)
    ctl.reset(plant.true_state(), fs.descent_setpoint(plant.true_state()))
    t, speeds = 0.0, []
    while fs.state != LANDED and t < height / params.descent_speed_m_s + 2.0:
        meas = plant.true_state()
        fs.update(t, setpoint_t=-1.0, odom_t=t, meas=meas)
        plant.command(ctl.update(meas, fs.descent_setpoint(meas)))
        plant.step(10)
        speeds.append(-plant.true_state().velocity[0, 2])
        t += 0.01
    assert fs.state == LANDED, t
    assert not plant.ground.crashes
    assert max(speeds[-50:]) < 1.5 * params.descent_speed_m_s
    assert plant.true_state().euler[0, 2] == pytest.approx(0.3, abs=0.02)
