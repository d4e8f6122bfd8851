"""The envelope at the inner loop's input (docs/reliability.md): setpoints beyond the vehicle's
tilt and thrust are clamped and counted; the controller never sees them raw."""

import numpy as np

from quad_attitude_ctl.core.base import make_inner
from quad_attitude_ctl.core.envelope import Envelope, EnvelopeParams
from quad_attitude_ctl.core.inner_loop import InnerLoop
from quad_attitude_ctl.core.triggers import make_trigger
from quad_core.state import Measurement
from quad_core.vehicles import PAPER002


def test_tilt_and_thrust_beyond_the_envelope_are_clamped_and_yaw_wrapped():
    env = Envelope(PAPER002, EnvelopeParams(max_tilt_rad=0.5))
    sp = np.array([[0.2, -0.1, 0.3, 15.0], [1.2, -0.9, 7.0, 1e4], [0.0, 0.0, -4.0, -3.0]])
    inside, clamped = env.clamp(sp)
    assert clamped.tolist() == [False, True, True]
    assert np.array_equal(inside[0], sp[0])
    assert np.allclose(inside[1], [0.5, -0.5, 7.0 - 2 * np.pi, 4 * PAPER002.rotor_max])
    assert np.allclose(inside[2], [0.0, 0.0, -4.0 + 2 * np.pi, 0.0])


def test_the_inner_loop_counts_clamped_setpoints_and_its_controller_sees_them_clamped():
    seen = []
    ctl = make_inner('pd', PAPER002, period=0.01)
    original = ctl.update
    ctl.update = lambda meas, sp: seen.append(sp.copy()) or original(meas, sp)
    loop = InnerLoop(ctl, make_trigger('periodic', {}, 0.01))
    meas = Measurement(0.0, np.zeros((1, 3)), np.zeros((1, 3)), np.array([[0.0, 0.0, 0.0, 1.0]]), np.zeros((1, 3)))
    hover = np.array([[0.0, 0.0, 0.0, PAPER002.hover_thrust]])
    loop.reset(meas, hover)
    loop.step(0.0, meas, hover)
    loop.step(0.01, meas, np.array([[1.4, 0.0, 0.0, 500.0]]))
    assert loop.counters()['clamped'] == 1
    assert seen[1][0, 0] == 1.0 and seen[1][0, 3] == 4 * PAPER002.rotor_max
