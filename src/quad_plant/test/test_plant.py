"""Core physics of the plant: hover, free fall, torque, RK4 order, mixer."""

import numpy as np
import pytest

from quad_core.vehicles import PAPER000, PAPER001, PAPER002, VEHICLES, Vehicle
from quad_plant.core.dynamics import QuadrotorPlant


def hover_command(v: Vehicle, torque=(0.0, 0.0, 0.0)) -> np.ndarray:
    return np.array([[v.hover_thrust, *torque]])


@pytest.mark.parametrize('name', sorted(VEHICLES))
def test_hover_holds_with_exactly_the_hover_thrust(name):
    v = VEHICLES[name]
    plant = QuadrotorPlant(v)
    plant.reset([1.0, -2.0, 3.0], yaw=0.3)
    plant.command(hover_command(v))
    plant.step(5000)
    assert np.allclose(plant.x[0, 0:3], [1.0, -2.0, 3.0], atol=1e-9)
    assert np.allclose(plant.x[0, 3:6], 0.0, atol=1e-9)
    assert np.allclose(plant.rotor_thrusts.sum(), v.hover_thrust)


def test_free_fall_follows_g_t_squared_over_two():
    v = PAPER000  # no drag
    plant = QuadrotorPlant(v)
    plant.reset([0.0, 0.0, 100.0])
    plant.command(np.zeros((1, 4)))
    plant.step(2000)
    t = plant.t
    assert t == pytest.approx(2.0)
    assert plant.x[0, 2] == pytest.approx(100.0 - 0.5 * v.gravity * t * t, abs=1e-9)
    assert plant.x[0, 5] == pytest.approx(-v.gravity * t, abs=1e-9)


@pytest.mark.parametrize('axis', [0, 1, 2])
def test_pure_torque_gives_angular_acceleration_tau_over_inertia(axis):
    v = PAPER002.scaled(drag_angular=1e-9)
    torque = [0.0, 0.0, 0.0]
    torque[axis] = 0.01
    plant = QuadrotorPlant(v)
    plant.reset([0.0, 0.0, 0.0])
    applied = plant.command(hover_command(v, torque))
    assert np.allclose(applied[0, 1:], torque)
    plant.step(100)
    expected = np.zeros(3)
    expected[axis] = 0.01 / v.inertia[axis] * plant.t
    assert np.allclose(plant.x[0, 10:13], expected, rtol=1e-6, atol=1e-12)


def _final_state(dt: float) -> np.ndarray:
    v = PAPER001  # product of inertia and drag: every term of the equations is active
    plant = QuadrotorPlant(v, dt=dt)
    plant.reset([0.0, 0.0, 1.0], yaw=0.2, velocity=[0.5, -0.3, 0.1])
    plant.x[0, 10:13] = [1.5, -2.0, 0.7]
    plant.command(np.array([[1.1 * v.hover_thrust, 2e-3, -1e-3, 5e-4]]))
    plant.step(int(round(0.64 / dt)))
    return plant.x[0].copy()


def test_rk4_converges_at_fourth_order():
    reference = _final_state(0.64 / 2560)
    errors = [np.linalg.norm(_final_state(0.64 / n) - reference) for n in (40, 80, 160)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(orders > 3.7), (errors, orders)
    assert np.all(orders < 4.4), (errors, orders)


def test_mixer_clips_each_rotor_to_its_limits():
    v = PAPER002
    plant = QuadrotorPlant(v)
    plant.reset([0.0, 0.0, 1.0])
    wrench = plant.command(np.array([[1000.0, 0.0, 0.0, 0.0]]))
    assert np.allclose(plant.rotor_thrusts, v.rotor_max)
    assert wrench[0, 0] == pytest.approx(4 * v.rotor_max)
    plant.command(np.array([[0.0, 1.0, 0.0, 0.0]]))
    assert np.all(plant.rotor_thrusts >= 0.0)


def _wrench_from_rotors(positions: np.ndarray, spins: np.ndarray, yaw_coeff: float, f: np.ndarray) -> np.ndarray:
    """Thrust and torques of rotor forces (0, 0, f_i) at body positions r_i: tau = sum r_i x F_i
    plus the rotors' reaction torques spin_i c f_i (written out here, not the plant's matrix)."""
    forces = np.zeros((4, 3))
    forces[:, 2] = f
    tau = np.cross(positions, forces).sum(axis=0)
    return np.array([f.sum(), tau[0], tau[1], tau[2] + yaw_coeff * np.dot(spins, f)])


def test_plus_frame_rotor_thrusts_solve_the_hand_written_mixer():
    v = Vehicle('t', mass=1.0, inertia=(0.01, 0.01, 0.02, 0.0), frame='+', arm=0.25, yaw_coeff=0.02, rotor_max=10.0)
    plant = QuadrotorPlant(v)
    thrust, tx, ty, tz = 12.0, 0.1, -0.2, 0.03
    plant.command(np.array([[thrust, tx, ty, tz]]))
    # Front (+x), left (+y), back, right: tau_x = arm (f2 - f4), tau_y = arm (f3 - f1),
    # tau_z = c (f1 - f2 + f3 - f4).
    arm, c = 0.25, 0.02
    front_back, left_right = (thrust + tz / c) / 2, (thrust - tz / c) / 2
    expected = [
        (front_back - ty / arm) / 2,
        (left_right + tx / arm) / 2,
        (front_back + ty / arm) / 2,
        (left_right - tx / arm) / 2,
    ]
    assert np.allclose(plant.rotor_thrusts[0], expected)


@pytest.mark.parametrize('frame,angles', [('+', (0, 90, 180, 270)), ('x', (45, 135, 225, 315))])
def test_rotor_forces_produce_the_commanded_wrench(frame, angles):
    v = Vehicle('t', mass=1.0, inertia=(0.01, 0.01, 0.02, 0.0), frame=frame, arm=0.2, yaw_coeff=0.016, rotor_max=10.0)
    plant = QuadrotorPlant(v)
    u = np.array([12.0, 0.1, -0.2, 0.03])
    plant.command(u[None, :])
    a = np.radians(angles)
    positions = np.c_[0.2 * np.cos(a), 0.2 * np.sin(a), np.zeros(4)]
    f = plant.rotor_thrusts[0]
    assert np.all((f >= 0) & (f <= 10.0))
    assert np.allclose(_wrench_from_rotors(positions, np.array([1, -1, 1, -1]), 0.016, f), u)


def test_batch_rows_equal_single_runs_and_scaling_changes_the_plant():
    heavy = PAPER002.scaled(mass=1.5)
    batch = QuadrotorPlant([PAPER002, heavy])
    batch.reset([0.0, 0.0, 1.0])
    batch.command(np.tile(hover_command(PAPER002), (2, 1)))
    batch.step(500)
    single = QuadrotorPlant(heavy)
    single.reset([0.0, 0.0, 1.0])
    single.command(hover_command(PAPER002))
    single.step(500)
    assert np.allclose(batch.x[1], single.x[0], atol=1e-12)
    assert batch.x[0, 2] == pytest.approx(1.0)
    assert batch.x[1, 2] < 0.9  # 50 % heavier with nominal hover thrust: it sinks


def test_disturbances_and_noise_are_seeded():
    from quad_plant.core.disturbances import DisturbanceParams, NoiseParams

    d = DisturbanceParams(force_std=0.2, torque_std=0.01)
    n = NoiseParams(position_std=(0.01, 0.01, 0.01), angle_std=0.01)
    runs = []
    for seed in (3, 3, 4):
        p = QuadrotorPlant(PAPER002, disturbance=d, noise=n, seed=seed)
        p.reset([0.0, 0.0, 1.0])
        p.command(hover_command(PAPER002))
        p.step(300)
        runs.append((p.x[0].copy(), p.measure().position[0]))
    assert np.array_equal(runs[0][0], runs[1][0]) and np.array_equal(runs[0][1], runs[1][1])
    assert not np.allclose(runs[0][0], runs[2][0])


def test_a_row_with_its_own_seed_flies_as_if_it_were_alone():
    # Per-row seeds (a Monte Carlo's per-run seeds): row 1 of a batch seeded [5, 6, 7] flies
    # exactly as in a batch seeded [8, 6, 9], and as the plant seeded 6 alone (to the rounding
    # of the batch integrator, a separate implementation), disturbances and noise included; a
    # one-row plant seeded [6] is the plant seeded 6.
    from quad_plant.core.disturbances import DisturbanceParams, NoiseParams

    d = DisturbanceParams(force_std=0.2, torque_std=0.01, hold_s=0.002)
    n = NoiseParams(position_std=(0.01, 0.01, 0.01), velocity_std=0.02, angle_std=0.01, rate_std=0.05)

    def fly(seed, batch: int) -> tuple[np.ndarray, np.ndarray]:
        p = QuadrotorPlant(PAPER002, batch=batch, disturbance=d, noise=n, seed=seed)
        p.reset([0.0, 0.0, 1.0])
        p.command(np.tile(hover_command(PAPER002), (batch, 1)))
        measured = []
        for _ in range(600):  # past a ROW_BLOCK of noise and of disturbance draws
            p.step(1)
            measured.append(p.measure().position.copy())
        return p.x.copy(), np.array(measured)

    alone_x, alone_m = fly(6, 1)
    batch_x, batch_m = fly([5, 6, 7], 3)
    other_x, other_m = fly([8, 6, 9], 3)
    np.testing.assert_array_equal(batch_x[1], other_x[1])
    np.testing.assert_array_equal(batch_m[:, 1], other_m[:, 1])
    np.testing.assert_allclose(batch_x[1], alone_x[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(batch_m[:, 1], alone_m[:, 0], rtol=0, atol=1e-12)
    assert not np.allclose(batch_m[:, 0], batch_m[:, 1])
    one_x, one_m = fly([6], 1)
    np.testing.assert_array_equal(one_x, alone_x)
    np.testing.assert_array_equal(one_m, alone_m)
    with pytest.raises(ValueError, match='2 seeds for a batch of 3'):
        QuadrotorPlant(PAPER002, batch=3, seed=[1, 2])


def test_batch_integrator_equals_the_single_vehicle_one_while_tilted_rotating_and_disturbed():
    # The batch path (B > 1) and the one-vehicle path are separate implementations of one model:
    # each row of a batch must be the single run, with force and torque steps acting and the
    # quaternion away from the identity (so its normalisation matters).
    from quad_core.rotations import euler_to_quat
    from quad_plant.core.disturbances import DisturbanceParams

    d = DisturbanceParams(
        step_force=(0.3, -0.2, 0.5), step_force_time=0.05, step_torque=(0.01, -0.02, 0.005), step_torque_time=0.1
    )
    vehicles = [PAPER001, PAPER001.scaled(mass=1.2)]
    u = np.array([[1.05 * PAPER001.hover_thrust, 2e-3, -1e-3, 5e-4]] * 2)

    def start(plant: QuadrotorPlant) -> QuadrotorPlant:
        plant.reset([0.0, 0.0, 1.0], velocity=[0.4, -0.1, 0.2])
        plant.x[:, 6:10] = euler_to_quat(np.array([0.3, -0.2, 0.8]))
        plant.x[:, 10:13] = [1.0, -0.5, 0.7]
        plant.command(u[: plant.batch])
        plant.step(300)
        return plant

    batch = start(QuadrotorPlant(vehicles, disturbance=d))
    for row, v in enumerate(vehicles):
        single = start(QuadrotorPlant(v, disturbance=d))
        assert np.allclose(batch.x[row], single.x[0], rtol=1e-12, atol=1e-12), row
    undisturbed = start(QuadrotorPlant(vehicles[0]))
    moved = batch.x[0] - undisturbed.x[0]
    assert np.linalg.norm(moved[3:6]) > 1e-3 and np.linalg.norm(moved[10:13]) > 1e-3  # both steps acted


@pytest.mark.parametrize('start_z', [2.0, 0.05], ids=['in-the-air', 'through-a-touchdown'])
def test_steps_integrated_together_equal_steps_one_at_a_time(start_z):
    # step(n) runs the steps under one held disturbance in one kernel call when no row touches
    # the ground on the way; it must fly exactly as n calls of step(1), a landing included.
    from quad_plant.core.disturbances import DisturbanceParams
    from quad_plant.core.ground import GroundParams

    d = DisturbanceParams(force_std=0.3, torque_std=0.01, hold_s=0.05)

    def fly(n: int) -> np.ndarray:
        p = QuadrotorPlant(PAPER002, batch=2, disturbance=d, seed=[1, 2], ground=GroundParams())
        p.reset([0.0, 0.0, start_z])
        p.command(np.tile([[0.5 * PAPER002.hover_thrust, 0.0, 0.0, 0.0]], (2, 1)))  # sinking
        for _ in range(400 // n):
            p.step(n)
        return np.concatenate([p.x.ravel(), [p.t]])

    one_at_a_time = fly(1)
    assert np.array_equal(fly(10), one_at_a_time) and np.array_equal(fly(40), one_at_a_time)
    if start_z < 1.0:
        assert np.all(one_at_a_time[[2, 15]] == 0.0)  # both rows came down and rest on the ground
