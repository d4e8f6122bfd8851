"""Plant physics beyond axis-aligned cases, each against a closed form or a conservation law
written here (not the plant's own equations), and the strength of noise and disturbances."""

import numpy as np
import pytest

from quad_core.rotations import euler_to_quat, quat_to_euler, quat_to_rotmat
from quad_core.vehicles import Vehicle
from quad_plant.core.disturbances import DisturbanceParams, Disturbances, NoiseParams
from quad_plant.core.dynamics import QuadrotorPlant

ASYMMETRIC = Vehicle('asym', mass=1.3, inertia=(0.011, 0.017, 0.029, 0.002), actuator='wrench', rotor_max=50.0)


def _spin(v: Vehicle, omega, euler=(0.0, 0.0, 0.0), dt=1e-3) -> QuadrotorPlant:
    plant = QuadrotorPlant(v, dt=dt)
    plant.reset([0.0, 0.0, 0.0])
    plant.x[0, 6:10] = euler_to_quat(np.array(euler))
    plant.x[0, 10:13] = omega
    plant.command(np.array([[0.0, 0.0, 0.0, 0.0]]))
    return plant


def test_tilted_thrust_accelerates_along_the_body_z_axis():
    # v(t) = (R e3 T / m - g e3) t with R fixed (no torque, no rate, no drag).
    v = Vehicle('t', mass=2.0, inertia=(0.02, 0.02, 0.04, 0.0), actuator='wrench', rotor_max=50.0)
    roll, pitch, yaw = 0.3, -0.2, 1.1
    plant = QuadrotorPlant(v)
    plant.reset([0.0, 0.0, 0.0], yaw=0.0)
    plant.x[0, 6:10] = euler_to_quat(np.array([roll, pitch, yaw]))
    plant.command(np.array([[30.0, 0.0, 0.0, 0.0]]))
    plant.step(500)
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    body_z = np.array([cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr])  # third column of Rz Ry Rx
    expected = (body_z * 30.0 / 2.0 - [0, 0, v.gravity]) * 0.5
    assert np.allclose(plant.x[0, 3:6], expected, atol=1e-9)
    assert np.allclose(quat_to_euler(plant.x[0, 6:10]), [roll, pitch, yaw], atol=1e-12)


def test_linear_drag_gives_terminal_velocity_m_g_over_k_and_exponential_decay():
    k = (0.4, 0.8, 1.3)
    v = Vehicle('drag', mass=1.5, inertia=(0.02, 0.02, 0.04, 0.0), drag_linear=k)
    plant = QuadrotorPlant(v, dt=2e-3)
    plant.reset([0.0, 0.0, 1000.0], velocity=[2.0, -1.0, 0.0])
    plant.command(np.zeros((1, 4)))
    plant.step(1000)  # 2 s: horizontal speed decays as exp(-k t / m)
    assert plant.x[0, 3] == pytest.approx(2.0 * np.exp(-0.4 * 2.0 / 1.5), rel=1e-9)
    assert plant.x[0, 4] == pytest.approx(-1.0 * np.exp(-0.8 * 2.0 / 1.5), rel=1e-9)
    plant.step(9000)  # 20 s = 17 time constants m / k_z
    assert plant.x[0, 5] == pytest.approx(-1.5 * v.gravity / 1.3, rel=1e-6)


def test_torque_free_tumble_keeps_angular_momentum_and_energy():
    # An asymmetric body with a product of inertia, spinning off its principal axes: the world
    # angular momentum R J omega and the energy omega.J omega / 2 are invariants.
    plant = _spin(ASYMMETRIC, [3.0, -2.0, 5.0], euler=(0.2, -0.4, 0.9), dt=5e-4)
    j = ASYMMETRIC.inertia_matrix
    assert j[0, 1] != 0

    def invariants():
        w = plant.x[0, 10:13]
        return quat_to_rotmat(plant.x[0, 6:10]) @ j @ w, 0.5 * w @ j @ w

    momentum0, energy0 = invariants()
    rates = []
    for _ in range(20):
        plant.step(200)
        rates.append(plant.x[0, 10:13].copy())
        momentum, energy = invariants()
        assert np.allclose(momentum, momentum0, rtol=1e-8, atol=1e-10)
        assert energy == pytest.approx(energy0, rel=1e-8)
    assert np.ptp(np.array(rates), axis=0).min() > 0.1  # the body rates really did change


def test_gyroscopic_coupling_follows_eulers_equations():
    # J omega' = -omega x J omega at the first instant, against a short step of the plant.
    omega = np.array([4.0, -3.0, 2.0])
    j = ASYMMETRIC.inertia_matrix
    expected = np.linalg.solve(j, -np.cross(omega, j @ omega))
    dt = 1e-6
    plant = _spin(ASYMMETRIC, omega, dt=dt)
    plant.step(1)
    assert np.allclose((plant.x[0, 10:13] - omega) / dt, expected, rtol=1e-4)
    assert np.abs(expected).min() > 1.0  # every axis is coupled here


def test_spin_about_a_principal_axis_turns_the_attitude_at_that_rate():
    # omega constant about body z: R(t) = R0 Rz(w t), the quaternion kinematics integrated.
    v = Vehicle('sym', mass=1.0, inertia=(0.02, 0.02, 0.04, 0.0), actuator='wrench')
    plant = _spin(v, [0.0, 0.0, 2.5], euler=(0.3, 0.2, 0.0))
    r0 = quat_to_rotmat(plant.x[0, 6:10]).copy()
    plant.step(1000)
    a = 2.5 * 1.0
    rz = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    assert np.allclose(quat_to_rotmat(plant.x[0, 6:10]), r0 @ rz, atol=1e-10)
    assert np.linalg.norm(plant.x[0, 6:10]) == pytest.approx(1.0, abs=1e-12)


def _plus_frame(mixer: str) -> Vehicle:
    return Vehicle(
        't', mass=1.0, inertia=(0.01, 0.01, 0.02, 0.0), frame='+', arm=0.25, yaw_coeff=0.02, rotor_max=10.0, mixer=mixer
    )


def test_yaw_last_mixer_gives_up_yaw_before_lift():
    # Hand allocation for '+', arm 0.25, c 0.02: thrust 4 N alone is 1 N per rotor; yaw 0.2 N m
    # alone is +-0.2 / (4 c) = +-2.5 N (spins +, -, +, -). The clipping mixer cuts the -1.5 N
    # rotors to 0 and lifts 7 N; yaw-last keeps 1 N - s 2.5 N >= 0, so s = 0.4: rotors 2, 0, 2, 0.
    u = np.array([[4.0, 0.0, 0.0, 0.2]])
    clip = QuadrotorPlant(_plus_frame('clip'))
    assert np.allclose(clip.command(u), [[7.0, 0.0, 0.0, 0.02 * 7.0]])
    yaw_last = QuadrotorPlant(_plus_frame('yaw_last'))
    wrench = yaw_last.command(u)
    assert np.allclose(yaw_last.rotor_thrusts, [[2.0, 0.0, 2.0, 0.0]])
    assert np.allclose(wrench, [[4.0, 0.0, 0.0, 0.08]])


def test_yaw_last_mixer_keeps_roll_and_a_yaw_that_fits():
    # Roll 0.5 N m on '+' is +-0.5 / (2 arm) = +-1 N on rotors 2 and 4; yaw 0.04 N m is +-0.5 N.
    u = np.array([[8.0, 0.5, 0.0, 0.04]])
    plant = QuadrotorPlant(_plus_frame('yaw_last'))
    wrench = plant.command(u)
    assert np.allclose(plant.rotor_thrusts, [[2.5, 2.5, 2.5, 0.5]])
    assert np.allclose(wrench, u)


def test_measurement_noise_has_the_configured_standard_deviation():
    n = NoiseParams(position_std=(0.01, 0.02, 0.03), velocity_std=0.05, angle_std=0.01, rate_std=0.1)
    plant = QuadrotorPlant(ASYMMETRIC, noise=n, seed=5)
    plant.reset([1.0, 2.0, 3.0], yaw=0.4)
    truth = plant.true_state()
    samples = 4000
    errors = {'position': [], 'velocity': [], 'euler': [], 'rates': []}
    for _ in range(samples):
        m = plant.measure()
        errors['position'].append(m.position[0] - truth.position[0])
        errors['velocity'].append(m.velocity[0] - truth.velocity[0])
        errors['euler'].append(quat_to_euler(m.quat[0]) - quat_to_euler(truth.quat[0]))
        errors['rates'].append(m.omega[0] - truth.omega[0])
    expected = {'position': [0.01, 0.02, 0.03], 'velocity': [0.05] * 3, 'euler': [0.01] * 3, 'rates': [0.1] * 3}
    # The sample std of N normals has relative std 1/sqrt(2N) = 1.1 %: 5 % is 4.5 sigma, and a
    # noise model off by a factor (a std used as a variance, a missing axis) is far outside.
    for name, e in errors.items():
        e = np.array(e)
        assert np.allclose(e.std(axis=0), expected[name], rtol=0.05), name
        assert np.all(np.abs(e.mean(axis=0)) < 5 * np.array(expected[name]) / np.sqrt(samples)), name


def test_random_disturbances_have_their_std_and_are_held_for_hold_s():
    p = DisturbanceParams(force_std=0.2, torque_std=0.01, accel_std=(0.0, 0.0, 0.5), hold_s=0.02)
    mass, inertia = np.array([1.5]), np.array([[0.01, 0.02, 0.03]])
    d = Disturbances(p, 1, np.random.default_rng(2), mass, inertia)
    forces, torques = [], []
    for k in range(5000):
        f, tau = d.sample(k * 0.02)
        f2, tau2 = d.sample(k * 0.02 + 0.019)  # still inside the same hold
        assert np.array_equal(f, f2) and np.array_equal(tau, tau2)
        forces.append(f[0].copy())
        torques.append(tau[0].copy())
    # z: the force std and m times the acceleration std combine as independent normals.
    force_std = [0.2, 0.2, np.hypot(0.2, 1.5 * 0.5)]
    assert np.allclose(np.std(forces, axis=0), force_std, rtol=0.05)
    assert np.allclose(np.std(torques, axis=0), 0.01, rtol=0.05)
    assert abs(np.corrcoef(np.array(forces)[1:, 0], np.array(forces)[:-1, 0])[0, 1]) < 0.06  # new draw each hold


def test_sine_and_step_disturbances_are_m_times_their_acceleration():
    p = DisturbanceParams(
        sine_accel=(0.3, 0.0, 0.1),
        sine_angular_accel=(0.0, 2.0, 0.0),
        sine_omega=2.0,
        step_force=(0.0, 1.0, 0.0),
        step_force_time=1.5,
    )
    mass, inertia = np.array([2.0]), np.array([[0.01, 0.02, 0.03]])
    d = Disturbances(p, 1, np.random.default_rng(0), mass, inertia)
    for t in (0.0, 0.7, 1.49, 1.5, 3.2):
        f, tau = d.sample(t)
        phase = 2.0 * t + np.array([0.0, np.pi / 2, 0.0])
        step = 1.0 if t >= 1.5 else 0.0
        assert np.allclose(f[0], [2.0 * 0.3 * np.sin(phase[0]), step, 2.0 * 0.1 * np.sin(phase[2])])
        assert np.allclose(tau[0], [0.0, 0.02 * 2.0 * np.sin(phase[1]), 0.0])
