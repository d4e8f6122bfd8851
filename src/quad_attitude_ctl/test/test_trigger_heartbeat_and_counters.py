"""What a heartbeat does, in-process with oracles written here (docs/triggers.md): it resets the
state a state-based rule measures from, as an event does, and the inner loop counts it as a
heartbeat, not as an event."""

import numpy as np

from quad_attitude_ctl.core.inner_loop import InnerLoop
from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, NONE, make_trigger
from quad_core.state import Measurement
from quad_core.vehicles import get_vehicle

PERIOD = 0.01
HOVER = np.array([[0.0, 0.0, 0.0, 15.0]])


def _meas(k: int, omega_x: float) -> Measurement:
    z = np.zeros((1, 3))
    return Measurement(k * PERIOD, z, z, np.array([[0.0, 0.0, 0.0, 1.0]]), np.array([[omega_x, 0.0, 0.0]]))


def test_a_heartbeat_moves_the_held_state_as_an_event_does():
    # A constant command never fires the rule: after the first sample only heartbeats send.
    trig = make_trigger('relative', {'margin_thrust': 1.0, 'margin_torque': 1.0, 'max_silence_s': 0.1}, PERIOD)
    u = HOVER.copy()
    reasons = []
    for k in range(25):
        reasons.append(int(trig.decide(k * PERIOD, u, u, _meas(k, 0.01 * k), HOVER)[0]))
        if reasons[-1] == HEARTBEAT:
            # The state at this heartbeat is what the trigger now holds: euler 0, omega_x = 0.01 k.
            assert np.array_equal(trig.held_x, [[0.0, 0.0, 0.0, 0.01 * k, 0.0, 0.0]]), (k, trig.held_x)
    assert reasons[0] == EVENT and [k for k, r in enumerate(reasons) if r == HEARTBEAT] == [10, 20]
    assert all(r == NONE for k, r in enumerate(reasons) if k not in (0, 10, 20))
    # Between sends the held state stays that of the last send (k = 20).
    assert np.array_equal(trig.held_x, [[0.0, 0.0, 0.0, 0.2, 0.0, 0.0]])


class _ConstantController:
    """The smallest inner controller: always the hover command (so only heartbeats send)."""

    batch = 1
    vehicle = get_vehicle('paper002')

    def reset(self, meas: Measurement, setpoint: np.ndarray) -> None:
        pass

    def update(self, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        return HOVER.copy()

    def trigger_terms(self) -> None:
        return None

    def applied(self, command: np.ndarray, sent: np.ndarray) -> None:
        pass


def test_the_inner_loop_counts_heartbeats_apart_from_events():
    trig = make_trigger('relative', {'margin_thrust': 1.0, 'margin_torque': 1.0, 'max_silence_s': 0.1}, PERIOD)
    loop = InnerLoop(_ConstantController(), trig)
    loop.reset(_meas(0, 0.0), HOVER)
    for k in range(100):  # t = 0 .. 0.99 s
        loop.step(k * PERIOD, _meas(k, 0.0), HOVER)
    # The first sample is an event; a constant command never fires again, so a heartbeat every
    # 0.1 s: at 0.1, 0.2, ..., 0.9 s.
    assert loop.counters() == {'samples': 100, 'sent': 10, 'events': 1, 'heartbeats': 9, 'clamped': 0}
