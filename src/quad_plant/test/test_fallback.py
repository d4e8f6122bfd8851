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
    # Within a second no more tilted than the braking allows (roll + pitch, so up to sqrt 2 of it),
    # and level once it rests.
    assert np.all(tilt[t > 1.0] < np.sqrt(2.0) * p.max_brake_tilt_rad), tilt[t > 1.0].max()
    sinking = (t > 1.5) & (z > 0.2)
    assert sinking.any() and np.allclose(v_z[sinking], -p.descent_speed_m_s, atol=0.05), v_z[sinking]
    assert landed_at is not None and landed_at < 5.0, landed_at
    assert not plant.ground.crashed[0]
    assert np.all(rows[t > landed_at + TICK_S, 4:] == 0.0)  # motors off once landed
    assert np.all(tilt[t >= landed_at] < 0.05), tilt[t >= landed_at].max()
    assert np.all(thrust >= 0.0)


def test_a_vehicle_resting_on_the_ground_gets_motors_off_at_once():
    vehicle = VEHICLES['paper002']
    plant = QuadrotorPlant(vehicle, dt=1e-3, ground=GroundParams())
    plant.reset(np.array([0.0, 0.0, 0.0]))
    u, landed = fallback_command(plant.true_state(), vehicle, FallbackParams())
    assert landed and np.all(u == 0.0)


def _fly_from_speed(p: FallbackParams, speed: float, seconds: float = 6.0):
    """From 1 m up, level, moving at speed (m/s) along x: the track of positions and whether the
    ground saw a crash."""
    vehicle = VEHICLES['paper002']
    plant = QuadrotorPlant(vehicle, dt=1e-3, ground=GroundParams())
    plant.reset(np.array([0.0, 0.0, 1.0]), velocity=np.array([speed, 0.0, 0.0]))
    track = []
    for _ in range(round(seconds / TICK_S)):
        u, _ = fallback_command(plant.true_state(), vehicle, p)
        plant.command(u)
        plant.step(round(TICK_S / 1e-3))
        track.append(plant.true_state().position[0].copy())
    return np.array(track), bool(plant.ground.crashed[0])


def test_it_brakes_the_horizontal_motion_within_the_distance_its_limits_allow():
    p, v0 = FallbackParams(), 3.0
    track, crashed = _fly_from_speed(p, v0)
    assert not crashed and track[-1, 2] == 0.0
    # Saturated at a = g tan(max tilt) down to the speed a / k_b, then exponential (v / k_b), plus
    # the levelling's lag: about 2.5 / w_n seconds at the first speed before the tilt is there.
    a_max = VEHICLES['paper002'].gravity * np.tan(p.max_brake_tilt_rad)
    v_sat = a_max / p.brake_gain
    bound = (v0**2 - v_sat**2) / (2 * a_max) + v_sat / p.brake_gain + v0 * 2.5 / p.level_frequency_rad_s
    assert np.max(np.abs(track[:, 1])) < 1e-9  # along x only
    assert 0.5 * bound < track[-1, 0] < bound, (track[-1, 0], bound)
    # Brakes to rest: the tilt's lag carries it back by at most a few centimetres.
    assert track[:, 0].max() - track[-1, 0] < 0.03, (track[:, 0].max(), track[-1, 0])
    unbraked, _ = _fly_from_speed(FallbackParams(brake_gain=0.0), v0)
    # Level only: it keeps its speed until it touches the ground 2 s later (1 m at 0.5 m/s).
    assert unbraked[-1, 0] > 2.0 * v0 - 0.2, unbraked[-1, 0]


def test_the_braking_tilt_is_limited_and_aims_against_the_motion():
    from quad_plant.core.fallback import braking_up_axis

    p = FallbackParams()
    d = braking_up_axis(np.array([30.0, -40.0]), 9.81, p)
    assert np.isclose(np.linalg.norm(d), 1.0) and np.isclose(np.arccos(d[2]), p.max_brake_tilt_rad)
    assert d[0] < 0 < d[1] and np.isclose(d[1] / d[0], -4.0 / 3.0)
    slow = braking_up_axis(np.array([0.1, 0.0]), 9.81, p)
    assert np.isclose(np.tan(np.arccos(slow[2])) * 9.81, p.brake_gain * 0.1)
    assert np.allclose(braking_up_axis(np.zeros(2), 9.81, p), (0.0, 0.0, 1.0))
