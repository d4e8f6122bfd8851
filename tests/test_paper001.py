"""Paper 001 headless (docs/papers.md §2.6-2.7): the cascade nonlinear
H-infinity flies the 65 s mission under random and step disturbances and sensor noise with the
paper's steady-state spec, position error under 5 cm and attitude error under 2 degrees.
One deterministic run (the 1000-run Monte Carlo is tests/test_montecarlo.py and bench/); about 25 s here."""

import numpy as np
import pytest

from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario


@pytest.fixture(scope='module')
def run():
    return simulate(get_scenario('paper001'), 'periodic')


def test_gains_come_from_the_weights_as_docs_papers_derives_them():
    from quad_position_ctl.core.controllers.hinf001 import hinf_gains

    kd, kp, ki = hinf_gains(1.2, 5.0, 2.0, 1.0, 0.74, np.array([0.01, 0.01, 0.01]))
    assert kd == pytest.approx(5.914, abs=1e-3) and kp == pytest.approx(7.876, abs=1e-3)
    assert ki == pytest.approx(2.275, abs=1e-3)
    # r != 1 and drag: c = (K_xi + 1/r^2)/m = (0.1 + 0.25)/0.74, worked by hand from docs/papers.md
    # §2.3: K_D = 4.5491 + 0.4730, K_P = 1.6667 + 4.5491 * 0.4730, K_I = 1.6667 * 0.4730.
    kd, kp, ki = hinf_gains(1.2, 5.0, 2.0, 2.0, 0.74, np.array([0.1, 0.1, 0.1]))
    assert np.allclose([kd, kp, ki], [[5.0221] * 3, [3.8183] * 3, [0.7883] * 3], atol=1e-4)


@pytest.mark.slow  # flies the scenario
def test_mission_meets_the_steady_state_spec(run):
    s = get_scenario('paper001')
    steady = run.t >= s.transient_s
    pos_err = np.abs(run.position[steady, 0] - run.reference[steady])
    att_err = np.abs(run.euler[steady, 0] - run.setpoint[steady, 0, :3])
    # Steady state as docs/papers.md §2.7 states it: position error (here its maximum) under 5 cm and
    # attitude error (its mean; the setpoint itself carries the sensor noise) under 2 degrees.
    assert np.max(pos_err) < 0.05, np.max(pos_err, axis=0)
    assert np.degrees(np.max(np.mean(att_err, axis=0))) < 2.0, np.degrees(np.mean(att_err, axis=0))
    assert run.report()['tracking']['rms_m'] < 0.05


# The matrices as docs/papers.md §2.1 prints them: the oracle for the matrix-free forms of the controller.
def rate_matrix(eta: np.ndarray) -> np.ndarray:
    """W(eta) with omega = W eta_dot for ZYX angles (B, 3, 3)."""
    phi, theta = eta[:, 0], eta[:, 1]
    sp, cp, st, ct = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    w = np.zeros((len(phi), 3, 3))
    w[:, 0, 0] = 1.0
    w[:, 0, 2] = -st
    w[:, 1, 1] = cp
    w[:, 1, 2] = sp * ct
    w[:, 2, 1] = -sp
    w[:, 2, 2] = cp * ct
    return w


def coriolis(eta: np.ndarray, eta_dot: np.ndarray, inertia: np.ndarray) -> np.ndarray:
    """Raffo's C(eta, eta_dot) (docs/papers.md §2.1), (B, 3, 3)."""
    ixx, iyy, izz = inertia
    phi, theta = eta[:, 0], eta[:, 1]
    dphi, dth, dpsi = eta_dot[:, 0], eta_dot[:, 1], eta_dot[:, 2]
    sp, cp, st, ct = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
    c = np.zeros((len(phi), 3, 3))
    c[:, 0, 1] = (iyy - izz) * (dth * cp * sp + dpsi * sp**2 * ct) + (izz - iyy) * dpsi * cp**2 * ct - ixx * dpsi * ct
    c[:, 0, 2] = (izz - iyy) * dpsi * cp * sp * ct**2
    c[:, 1, 0] = (izz - iyy) * (dth * cp * sp + dpsi * sp**2 * ct) + (iyy - izz) * dpsi * cp**2 * ct + ixx * dpsi * ct
    c[:, 1, 1] = (izz - iyy) * dphi * cp * sp
    c[:, 1, 2] = -ixx * dpsi * st * ct + iyy * dpsi * sp**2 * st * ct + izz * dpsi * cp**2 * st * ct
    c[:, 2, 0] = (iyy - izz) * dpsi * ct**2 * sp * cp - ixx * dth * ct
    c[:, 2, 1] = (
        (izz - iyy) * (dth * cp * sp * st + dphi * sp**2 * ct)
        + (iyy - izz) * dphi * cp**2 * ct
        + ixx * dpsi * st * ct
        - iyy * dpsi * sp**2 * st * ct
        - izz * dpsi * cp**2 * st * ct
    )
    c[:, 2, 2] = (
        (iyy - izz) * dphi * cp * sp * ct**2
        - iyy * dth * sp**2 * ct * st
        - izz * dth * cp**2 * ct * st
        + ixx * dth * ct * st
    )
    return c


def test_inner_law_without_matrices_equals_the_matrix_forms():
    from quad_attitude_ctl.core.controllers.hinf001 import (
        coriolis_times,
        euler_inertia_times,
        euler_torque_to_body,
    )

    rng = np.random.default_rng(4)
    eta, eta_dot, v = rng.uniform(-0.6, 0.6, (50, 3)), rng.normal(0, 2, (50, 3)), rng.normal(0, 1, (50, 3))
    # The kernels' Python source works elementwise on arrays as on the floats they are compiled for.
    trig = np.sin(eta[:, 0]), np.cos(eta[:, 0]), np.sin(eta[:, 1]), np.cos(eta[:, 1])
    inertia = np.array([4e-3, 5e-3, 8e-3])
    w = rate_matrix(eta)
    j = np.transpose(w, (0, 2, 1)) @ (inertia[:, None] * w)
    got = np.stack(euler_inertia_times.py_func(*trig, *inertia, *v.T), -1)
    assert np.allclose(got, np.einsum('bij,bj->bi', j, v), rtol=1e-12, atol=1e-15)
    got = np.stack(coriolis_times.py_func(*trig, *eta_dot.T, *inertia, *v.T), -1)
    assert np.allclose(got, np.einsum('bij,bj->bi', coriolis(eta, eta_dot, inertia), v), rtol=1e-10, atol=1e-15)
    body = np.linalg.solve(np.transpose(w, (0, 2, 1)), v[:, :, None])[:, :, 0]
    got = np.stack(euler_torque_to_body.py_func(*trig, *v.T), -1)
    assert np.allclose(got, body, rtol=1e-10, atol=1e-12)
    # Compiled on floats, row by row, they give what the source gives.
    row = (*(t[0] for t in trig), *eta_dot[0], *inertia, *v[0])
    assert np.allclose(coriolis_times(*row), coriolis_times.py_func(*row), rtol=1e-13, atol=1e-16)
