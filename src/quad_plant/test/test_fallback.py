"""The vehicle-side fallback (docs/failsafes.md, "The plant"): from a tilted, spinning, sinking
start it levels, descends at its speed, lands softly and turns the motors off."""

import numpy as np
import pytest

from quad_core.rotations import euler_to_quat
from quad_core.vehicles import VEHICLES
from quad_plant.core.dynamics import QuadrotorPlant
from quad_plant.core.fallback import FallbackParams, fallback_command
from quad_plant.core.ground import GroundParams

TICK_S = 0.004  # the plant node's default tick (250 Hz): the fallback is recomputed once per tick


def _fly_fallback(name: str, seconds: float, p: FallbackParams):
    vehicle = VEHICLES[name]
    plant = QuadrotorPlant(vehicle, dt=1e-3, ground=GroundParams())
    plant.reset(np.array([0.0, 0.0, 1.5]), velocity=np.array([0.3, 0.0, -1.0]))
    plant.x[0, 6:10] = euler_to_quat(np.array([0.5, -0.4, 1.0]))
    plant.x[0, 10:13] = (2.0, -1.0, 0.5)
    rows, landed_at = [], None
    for _ in range(round(seconds / TICK_S)):
        u, landed = fallback_command(plant.true_state(), vehicle, p)
        if landed and landed_at is None:
            landed_at = plant.t
        plant.command(u)
        plant.step(round(TICK_S / 1e-3))
        s = plant.true_state()
        rows.append((plant.t, abs(s.euler[0, 0]) + abs(s.euler[0, 1]), s.velocity[0, 2], s.position[0, 2], *u[0]))
    return plant, np.array(rows), landed_at


@pytest.mark.parametrize('name', sorted(VEHICLES))
def test_it_levels_descends_at_its_speed_and_lands_without_a_crash(name):
    p = FallbackParams()
    plant, rows, landed_at = _fly_fallback(name, 6.0, p)
    t, tilt, v_z, z, thrust = rows[:, 0], rows[:, 1], rows[:, 2], rows[:, 3], rows[:, 4]
    assert np.all(tilt[t > 1.0] < 0.05), tilt[t > 1.0].max()  # level within a second
    sinking = (t > 1.5) & (z > 0.2)
    assert sinking.any() and np.allclose(v_z[sinking], -p.descent_speed_m_s, atol=0.05), v_z[sinking]
    assert landed_at is not None and landed_at < 5.0, landed_at
    assert not plant.ground.crashed[0]
    assert np.all(rows[t > landed_at + TICK_S, 4:] == 0.0)  # motors off once landed
    assert np.all(thrust >= 0.0)


def test_a_vehicle_resting_on_the_ground_gets_motors_off_at_once():
    vehicle = VEHICLES['paper002']
    plant = QuadrotorPlant(vehicle, dt=1e-3, ground=GroundParams())
    plant.reset(np.array([0.0, 0.0, 0.0]))
    u, landed = fallback_command(plant.true_state(), vehicle, FallbackParams())
    assert landed and np.all(u == 0.0)
