"""The position loop's failsafe state machine without ROS (core/failsafe.py, docs/failsafes.md)."""

import numpy as np

from quad_core.state import Measurement
from quad_position_ctl.core.failsafe import (
    IDLE_ON_GROUND,
    LANDED,
    ODOM_BACK,
    ODOM_LOST,
    REFERENCE_BACK,
    REFERENCE_HELD,
    PositionFailsafe,
    on_the_ground,
)


def _started() -> PositionFailsafe:
    fs = PositionFailsafe()
    assert fs.controller_reset()  # the first sample initialises the controller
    assert not fs.controller_reset()
    return fs


def test_stale_odometry_is_lost_once_then_back_with_a_controller_reset():
    fs = _started()
    assert fs.watch_odometry(0.25, 0.25) is None  # as old as the timeout: still fresh
    assert fs.watch_odometry(0.2501, 0.25) == ODOM_LOST and fs.odom_lost
    assert fs.watch_odometry(5.0, 0.25) is None  # still lost: no second transition
    assert fs.counts[ODOM_LOST] == 1 and not fs.controller_reset()
    assert fs.watch_odometry(0.01, 0.25) == ODOM_BACK and not fs.odom_lost
    assert fs.controller_reset() and not fs.controller_reset()
    fs.watch_odometry(1.0, 0.25)
    assert fs.counts[ODOM_LOST] == 2


def test_a_zero_timeout_never_fires():
    fs = _started()
    assert fs.watch_odometry(1e9, 0.0) is None and fs.watch_reference(1e9, 0.0) is None
    assert not fs.odom_lost and not fs.reference_held and fs.counts == {ODOM_LOST: 0, REFERENCE_HELD: 0}


def test_a_stale_planner_reference_is_held_until_it_comes_back():
    fs = _started()
    assert fs.watch_reference(1.0, 1.0) is None
    assert fs.watch_reference(1.5, 1.0) == REFERENCE_HELD and fs.reference_held
    assert fs.watch_reference(2.0, 1.0) is None
    assert fs.watch_reference(0.0, 1.0) == REFERENCE_BACK and not fs.reference_held
    assert fs.counts[REFERENCE_HELD] == 1
    assert not fs.controller_reset()  # holding a position does not restart the controller


def test_a_landing_ends_only_when_arrived_and_resting():
    fs = _started()
    assert fs.check_landed(arrived=True, on_ground=True) is None  # no landing asked
    assert not fs.awaiting_touchdown
    fs.fly(landing=True)
    assert fs.awaiting_touchdown
    assert fs.check_landed(arrived=False, on_ground=True) is None
    assert fs.check_landed(arrived=True, on_ground=False) is None
    assert fs.check_landed(arrived=True, on_ground=True) == LANDED and fs.landed
    assert not fs.awaiting_touchdown
    assert fs.check_landed(arrived=True, on_ground=True) is None  # said once


def test_a_take_off_from_the_ground_restarts_the_controller():
    fs = _started()
    fs.fly(landing=True)
    fs.check_landed(True, True)
    fs.fly(landing=True)  # a second landing on the ground changes nothing
    assert fs.landed and not fs.controller_reset()
    fs.fly()
    assert not fs.landed and not fs.landing and fs.controller_reset()


def test_on_the_ground_before_any_planner_it_idles():
    fs = _started()
    assert fs.idle_before_planner(on_ground=False) is None and not fs.landed
    assert fs.idle_before_planner(on_ground=True) == IDLE_ON_GROUND and fs.landed
    fs.fly()
    assert not fs.landed and fs.controller_reset()


def test_the_reference_topic_taking_over_cancels_a_landing():
    fs = _started()
    fs.fly(landing=True)
    fs.follow_topic()
    assert fs.check_landed(arrived=True, on_ground=True) is None and not fs.landed


def _at(z: float, vz: float) -> Measurement:
    return Measurement(
        0.0, np.array([[0.0, 0.0, z]]), np.array([[0.0, 0.0, vz]]), np.array([[0.0, 0.0, 0.0, 1.0]]), np.zeros((1, 3))
    )


def test_on_the_ground_needs_low_and_slow():
    assert on_the_ground(_at(0.05, 0.0)) and on_the_ground(_at(0.0, -0.19))
    assert not on_the_ground(_at(0.051, 0.0)) and not on_the_ground(_at(0.0, -0.2))


def test_services_refuse_what_the_vehicle_cannot_do():
    from quad_msgs_util.interfaces import VEHICLE_STATES
    from quad_position_ctl.core.failsafe import CANNOT_FLY, service_refusal

    assert service_refusal('flying', have_odometry=False) == 'no odometry yet'
    assert 'crashed' in service_refusal('crashed', True) and 'motors are off' in service_refusal('motors_off', True)
    for state in ('held', 'flying', 'levelling', 'landed', None):
        assert service_refusal(state, True) is None, state
    assert set(CANNOT_FLY) <= set(VEHICLE_STATES)  # spelt as the plant says them
