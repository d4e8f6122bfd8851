"""Every outer controller in closed loop with a point mass written here (attitude tracked at
once, the thrust along body z) under a constant force: the steady state each law must reach,
derived by hand: a PD settles where its spring balances the force, a law with integral or
robust action removes the error."""

import numpy as np
import pytest

from quad_core.rotations import euler_to_quat, euler_to_rotmat
from quad_core.state import Measurement
from quad_core.vehicles import PAPER001, PAPER002
from quad_position_ctl.core.base import make_outer
from quad_position_ctl.core.references import make_reference

FORCE = np.array([0.05, -0.05, 0.3])  # N, world frame
TARGET = np.array([0.0, 0.0, 1.0])
PERIOD = 0.02


def _fly(name: str, values: dict | None = None, seconds: float = 120.0) -> np.ndarray:
    """Position errors (N, 3) of a hover at TARGET from an offset start, yaw 0.4 rad at start."""
    v = PAPER002
    ctl = make_outer(name, v, values, period=PERIOD)
    ref = make_reference('hover', {'position': tuple(TARGET)})
    p, vel = np.array([0.3, -0.2, 0.8]), np.zeros(3)
    quat = euler_to_quat(np.array([[0.0, 0.0, 0.4]]))

    def measure(t: float) -> Measurement:
        return Measurement(t, p[None].copy(), vel[None].copy(), quat.copy(), np.zeros((1, 3)))

    ctl.reset(measure(0.0), ref.sample(0.0))
    errors, h = [], PERIOD / 10
    for k in range(int(seconds / PERIOD)):
        sp = ctl.update(measure(k * PERIOD), ref.sample(k * PERIOD))[0]
        quat = euler_to_quat(sp[None, :3])  # a perfect inner loop
        acc = euler_to_rotmat(sp[:3])[:, 2] * sp[3] / v.mass - [0.0, 0.0, v.gravity] + FORCE / v.mass
        for _ in range(10):
            vel += h * acc
            p += h * vel
        errors.append(p - TARGET)
    return np.array(errors)


def _settled(errors: np.ndarray) -> np.ndarray:
    last = errors[-int(10 / PERIOD) :]
    assert np.all(np.ptp(last, axis=0) < 1e-3), np.ptp(last, axis=0)  # it has stopped moving
    return last[-1]


def test_pd_settles_where_its_spring_balances_the_force():
    # m kp e = f per axis (the PD's own thrust model is exact here: no tilt coupling in z).
    e = _settled(_fly('pd'))
    p = make_outer('pd', PAPER002).p
    expected = FORCE / (PAPER002.mass * np.array([p.kp_xy, p.kp_xy, p.kp_z]))
    assert np.allclose(e, expected, rtol=0.01), (e, expected)


def test_paper002_nominal_settles_at_its_static_error_and_the_robust_filter_removes_it():
    # Nominal (eq. 4 with u^RC = 0): z settles at e_z = f_z / (m k_z1); x and y where
    # (g - k_z1 e_z) u = f / m with u = -k1 e / b, the specific thrust the tilt really gets.
    p = make_outer('rct002_nominal', PAPER002).p
    k1, b = np.array(p.k1), np.array(p.b)
    e_z = FORCE[2] / (PAPER002.mass * k1[2])
    specific_thrust = PAPER002.gravity - k1[2] * e_z
    expected = np.r_[FORCE[:2] * b[:2] / (PAPER002.mass * k1[:2] * specific_thrust), e_z]
    nominal = _settled(_fly('rct002_nominal', seconds=240.0))
    assert np.allclose(nominal, expected, rtol=0.01), (nominal, expected)
    # The robust compensator's filter has unit gain at DC: a constant force is cancelled.
    robust = _fly('rct002', seconds=240.0)
    assert np.all(np.abs(robust[-int(10 / PERIOD) :]) < 2e-3)  # measured below 4e-4


@pytest.mark.parametrize('name', ['hinf001', 'rise000'])
def test_integral_action_removes_the_error(name):
    e = _fly(name)
    last = e[-int(10 / PERIOD) :]
    # rise000 is paper 000's height loop (z, with roll and pitch from the reference): only z.
    axes = [2] if name == 'rise000' else [0, 1, 2]
    assert np.all(np.abs(last[:, axes]) < 1e-3), np.abs(last).max(axis=0)


def test_adaptive_fuzzy_keeps_the_error_below_the_pd_static_error():
    # No integrator, but the adaptive weights learn the force: measured 2e-3 m in x, y and
    # 1.1e-2 m in z, against the PD's 1.6e-2 and 4.7e-2.
    e = _settled(_fly('afdsc003'))
    assert np.all(np.abs(e) < np.array([5e-3, 5e-3, 2.5e-2])), e


def test_pd_with_an_integral_gain_removes_the_error():
    e = _settled(_fly('pd', {'ki': 0.5}))
    assert np.all(np.abs(e) < 1e-6), e  # its spring alone leaves 1.6e-2 and 4.7e-2 m


def _track_helix(name: str, vehicle, with_drag: bool, seconds: float = 40.0) -> float:
    """Largest distance to a climbing circle (1 m, 10 s per turn, 0.63 m/s) after 20 s; with_drag:
    the point mass feels the vehicle's linear drag (for the law that models it)."""
    ctl = make_outer(name, vehicle, period=PERIOD)
    ref = make_reference('helix', {'radius': 1.0, 'period': 10.0, 'climb_rate': 0.1, 'ramp_s': 2.0})
    p, vel = np.array(ref.sample(0.0).position, float), np.zeros(3)
    quat = euler_to_quat(np.zeros((1, 3)))

    def measure(t: float) -> Measurement:
        return Measurement(t, p[None].copy(), vel[None].copy(), quat.copy(), np.zeros((1, 3)))

    ctl.reset(measure(0.0), ref.sample(0.0))
    drag, h, errors = np.array(vehicle.drag_linear) * with_drag, PERIOD / 10, []
    for k in range(int(seconds / PERIOD)):
        sp = ctl.update(measure(k * PERIOD), ref.sample(k * PERIOD))[0]
        quat = euler_to_quat(sp[None, :3])
        thrust = euler_to_rotmat(sp[:3])[:, 2] * sp[3] / vehicle.mass - [0.0, 0.0, vehicle.gravity]
        for _ in range(10):
            vel += h * (thrust - drag * vel / vehicle.mass)
            p += h * vel
        errors.append(np.linalg.norm(p - ref.sample((k + 1) * PERIOD).position))
    return max(errors[int(20.0 / PERIOD) :])


@pytest.mark.parametrize(
    'name, vehicle, with_drag, bound',
    [
        # Twice the largest error measured: 1.1e-3, 4.3e-4 (paper 001's vehicle and its drag,
        # which hinf001 feeds forward), 6.9e-3, 8.8e-3 and 8.6e-3 m; a velocity error of the wrong
        # sign, a feed-forward missing or a drag term turned around is tens of millimetres.
        ('pd', PAPER002, False, 2.2e-3),
        ('hinf001', PAPER001, True, 9e-4),
        ('rct002', PAPER002, False, 1.4e-2),
        ('rct002_nominal', PAPER002, False, 1.8e-2),
        ('afdsc003', PAPER002, False, 1.7e-2),
    ],
)
def test_a_climbing_circle_is_tracked(name, vehicle, with_drag, bound):
    assert _track_helix(name, vehicle, with_drag) < bound
