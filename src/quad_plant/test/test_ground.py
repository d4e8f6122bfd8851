"""The ground at z = 0: resting, take-off, landing, crashes, free space when disabled
(docs/failsafes.md, "Ground")."""

import numpy as np
import pytest

from quad_core.vehicles import PAPER002
from quad_plant.core.dynamics import QuadrotorPlant
from quad_plant.core.ground import GroundParams

WITH_GROUND = GroundParams()


def _plant(z, batch=1, thrust=0.0, ground=WITH_GROUND):
    plant = QuadrotorPlant(PAPER002, batch=batch, dt=1e-3, ground=ground)
    plant.reset(np.array([0.0, 0.0, z]), yaw=0.4)
    plant.command(np.tile([thrust, 0.0, 0.0, 0.0], (batch, 1)))
    return plant


def test_a_vehicle_on_the_ground_with_motors_idle_rests_without_sinking():
    plant = _plant(0.0)
    plant.step(2000)
    s = plant.true_state()
    assert s.position[0, 2] == 0.0 and np.all(s.velocity == 0.0)
    assert s.euler[0, 2] == pytest.approx(0.4)
    assert not plant.ground.crashed[0]


def test_it_takes_off_with_more_than_its_weight():
    plant = _plant(0.0, thrust=1.2 * PAPER002.hover_thrust)
    plant.step(1000)
    # 0.2 g upwards for 1 s: 0.98 m (less a little drag).
    assert plant.true_state().position[0, 2] == pytest.approx(0.5 * 0.2 * PAPER002.gravity, rel=0.05)


def test_a_slow_touchdown_lands_and_a_fast_one_is_a_crash_at_the_time_and_speed_of_impact():
    landed = _plant(0.1)  # falls 0.1 m: 1.4 m/s, below crash_speed 2 m/s
    landed.step(1000)
    assert landed.true_state().position[0, 2] == 0.0 and not landed.ground.crashes
    crashed = _plant(1.0)  # falls 1 m: 4.4 m/s
    crashed.step(1000)
    crash = crashed.ground.crashes[0]
    g = PAPER002.gravity  # free fall, less a little linear drag
    assert crash.t == pytest.approx(np.sqrt(2.0 / g), rel=0.02)
    assert crash.speed == pytest.approx(np.sqrt(2.0 * g), rel=0.05)
    frozen = crashed.true_state()
    crashed.command(np.array([[2.0 * PAPER002.hover_thrust, 0.1, 0.0, 0.0]]))
    crashed.step(500)
    assert np.array_equal(crashed.true_state().position, frozen.position)
    assert crashed.t == pytest.approx(1.5)


def test_a_tilted_touchdown_is_a_crash():
    plant = QuadrotorPlant(PAPER002, dt=1e-3, ground=GroundParams())
    plant.reset(np.array([0.0, 0.0, 0.05]))
    plant.x[0, 6:10] = [np.sin(0.6), 0.0, 0.0, np.cos(0.6)]  # rolled 1.2 rad
    plant.command(np.zeros((1, 4)))
    plant.step(500)
    assert plant.ground.crashes[0].tilt == pytest.approx(1.2, abs=0.02)


def test_batch_rows_touch_the_ground_as_single_vehicles_do():
    batch = _plant(0.0, batch=3)
    batch.x[:, 2] = [0.0, 0.1, 1.0]
    batch.command(np.array([[1.2 * PAPER002.hover_thrust, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]))
    batch.step(1500)
    for row, (z, thrust) in enumerate([(0.0, 1.2 * PAPER002.hover_thrust), (0.1, 0.0), (1.0, 0.0)]):
        one = _plant(z, thrust=thrust)
        one.step(1500)
        assert np.allclose(batch.x[row], one.x[0], atol=1e-9), row
        assert (row in batch.ground.crashes) == (0 in one.ground.crashes)


def test_without_a_ground_the_vehicle_falls_through_z_0():
    for ground in (None, GroundParams(enabled=False)):
        plant = _plant(0.0, ground=ground)
        plant.step(1000)
        assert plant.true_state().position[0, 2] < -0.9 * 0.5 * PAPER002.gravity  # g/2, less drag
