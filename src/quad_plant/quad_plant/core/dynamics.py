"""6-DOF rigid-body quadrotor with a rotor mixer, fixed-step RK4, zero-order-hold inputs.

State rows x = [p (3, world ENU), v (3, world), q (4, body->world, x y z w), omega (3, body FLU)].
Equations (Newton-Euler, the common form of papers 001 eq.1-2, 002 eq.1, 003 eq.1-4):
    p' = v
    m v' = R e3 T - D_lin v + F_ext - m g e3
    q' = 1/2 q (x) [omega, 0]
    I omega' = tau - omega x I omega - D_ang omega + tau_ext
T and tau are what the rotors deliver after the mixer clips each rotor to [0, rotor_max] (or, for
a vehicle with actuator 'wrench', the commanded thrust in [0, 4 rotor_max] and torques).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from quad_msgs_util.core.rotations import euler_to_quat
from quad_msgs_util.core.state import Measurement

from .disturbances import DisturbanceParams, Disturbances, MeasurementNoise, NoiseParams
from .vehicles import Vehicle

STATE_SIZE = 13


class QuadrotorPlant:
    """A batch of B quadrotors integrated in lockstep (B = 1 for one vehicle)."""

    def __init__(self, vehicles: Vehicle | Sequence[Vehicle], batch: int | None = None,
                 dt: float = 1e-3, disturbance: DisturbanceParams | None = None,
                 noise: NoiseParams | None = None, seed: int = 0,
                 disturbance_overrides: dict | None = None) -> None:
        if isinstance(vehicles, Vehicle):
            vehicles = [vehicles] * (batch or 1)
        vehicles = list(vehicles)
        if batch is not None and len(vehicles) != batch:
            raise ValueError(f'{len(vehicles)} vehicles for a batch of {batch}')
        if not dt > 0:
            raise ValueError(f'physics step must be positive, got {dt}')
        self.vehicles = vehicles
        self.batch = b = len(vehicles)
        self.dt = dt
        self.mass = np.array([v.mass for v in vehicles])
        self.gravity = np.array([v.gravity for v in vehicles])
        self.inertia = np.stack([v.inertia_matrix for v in vehicles])
        self.inertia_inv = np.linalg.inv(self.inertia)
        self.drag_linear = np.array([v.drag_linear for v in vehicles], float)
        self.drag_angular = np.array([v.drag_angular for v in vehicles], float)
        self.thrust_gain = np.array([v.thrust_gain for v in vehicles], float)
        self.torque_gain = np.array([v.torque_gain for v in vehicles], float)
        self.rotor_max = np.array([v.rotor_max for v in vehicles], float)
        ixx, iyy, izz, ixy = (np.array([v.inertia[k] for v in vehicles], float) for k in range(4))
        self._inertia_terms = (ixx, iyy, ixy, izz)
        self._drag_lin = self.drag_linear.T.copy()
        self._drag_ang = self.drag_angular.T.copy()
        self.alloc = np.stack([v.allocation() for v in vehicles])
        self.alloc_inv = np.linalg.inv(self.alloc)
        self.direct = np.array([v.actuator == 'wrench' for v in vehicles])
        self.yaw_last = np.array([v.mixer == 'yaw_last' for v in vehicles])
        seeds = np.random.SeedSequence(seed).spawn(2)
        self.disturbances = Disturbances(disturbance or DisturbanceParams(), b,
                                         np.random.default_rng(seeds[0]), self.mass,
                                         np.stack([np.diag(i) for i in self.inertia]),
                                         **(disturbance_overrides or {}))
        self.noise = MeasurementNoise(noise or NoiseParams(), np.random.default_rng(seeds[1]))
        self.t = 0.0
        self.x = np.zeros((b, STATE_SIZE))
        self.x[:, 9] = 1.0
        self.rotor_thrusts = np.zeros((b, 4))
        self._wrench = np.zeros((b, 4))
        self._k_one = self._columns(True) if b == 1 else None
        self._k_batch = self._columns(False)

    def reset(self, position: np.ndarray, yaw: float | np.ndarray = 0.0,
              velocity: np.ndarray | None = None, t: float = 0.0) -> None:
        """Put every vehicle at rest (or at velocity) at position with the given yaw."""
        self.t = t
        self.x[:] = 0.0
        self.x[:, 0:3] = np.broadcast_to(position, (self.batch, 3))
        if velocity is not None:
            self.x[:, 3:6] = np.broadcast_to(velocity, (self.batch, 3))
        euler = np.zeros((self.batch, 3))
        euler[:, 2] = yaw
        self.x[:, 6:10] = euler_to_quat(euler)
        self.command(np.zeros((self.batch, 4)))

    def command(self, u: np.ndarray) -> np.ndarray:
        """Hold u = [thrust N, tau_x, tau_y, tau_z N m] (B, 4) until the next command.

        The mixer turns u into rotor thrusts clipped to [0, rotor_max]; for a vehicle with mixer
        'yaw_last' (PX4's mixer desaturates yaw first) thrust, roll and pitch are mixed, the yaw
        part is scaled down until every rotor fits, and what still does not fit is clipped.
        Without the priority a yaw demand at low collective thrust turns into extra lift when
        rotors clip at zero (seen in the paper 001 Monte Carlo: light vehicles could not
        descend). The plant applies the wrench the rotors really produce; returns that wrench."""
        u = np.asarray(u, float).reshape(self.batch, 4)
        if not self.yaw_last.any():
            return self._apply(u, np.clip(np.einsum('bij,bj->bi', self.alloc_inv, u), 0.0,
                                          self.rotor_max[:, None]))
        no_yaw = u.copy()
        no_yaw[:, 3] = 0.0
        f = np.einsum('bij,bj->bi', self.alloc_inv, no_yaw)
        f_yaw = self.alloc_inv[:, :, 3] * u[:, 3:4]
        top = self.rotor_max[:, None]
        # Largest share of the yaw part that keeps each rotor in [0, top] (from the side it moves to).
        room = np.where(f_yaw > 0, top - f, f) / np.maximum(np.abs(f_yaw), 1e-12)
        scale = np.clip(np.min(room, axis=1), 0.0, 1.0)
        f = np.clip(f + np.where(self.yaw_last, scale, 1.0)[:, None] * f_yaw, 0.0, top)
        return self._apply(u, f)

    def _apply(self, u: np.ndarray, f: np.ndarray) -> np.ndarray:
        self.rotor_thrusts = f
        w = np.einsum('bij,bj->bi', self.alloc, f)
        if self.direct.any():
            direct = u.copy()
            direct[:, 0] = np.clip(u[:, 0], 0.0, 4 * self.rotor_max)
            w = np.where(self.direct[:, None], direct, w)
        w[:, 0] *= self.thrust_gain
        w[:, 1:] *= self.torque_gain
        self._wrench = w
        return w

    @property
    def applied_wrench(self) -> np.ndarray:
        return self._wrench

    def _columns(self, batch_one: bool) -> tuple:
        """Per-vehicle constants as columns: Python floats for B = 1, (B,) arrays otherwise."""
        a, b, c, d = self._inertia_terms
        cols = (self.mass, self.gravity, a, b, c, d, a * b - c * c,
                *self._drag_lin, *self._drag_ang)
        return tuple(float(v[0]) for v in cols) if batch_one else cols

    @staticmethod
    def derivative(x: tuple, wrench: tuple, ext: tuple | None, k: tuple) -> tuple:
        """x' of the equations in the module docstring, on state columns.

        Every argument is a tuple of columns that are either Python floats (one vehicle) or (B,)
        arrays (a batch): the same arithmetic serves both, and for one vehicle it avoids numpy's
        per-call overhead, which would otherwise dominate a 1 kHz lockstep loop."""
        _, _, _, vx, vy, vz, qx, qy, qz, qw, wx, wy, wz = x
        thrust, tx, ty, tz = wrench
        m, g, a, b, c, d, det, dlx, dly, dlz, dax, day, daz = k
        ax = 2 * (qx * qz + qw * qy) * thrust - dlx * vx
        ay = 2 * (qy * qz - qw * qx) * thrust - dly * vy
        az = (1 - 2 * (qx * qx + qy * qy)) * thrust - dlz * vz
        # I = [[a, -c, 0], [-c, b, 0], [0, 0, d]]: principal axes plus the x-y product (paper 001).
        iwx, iwy, iwz = a * wx - c * wy, b * wy - c * wx, d * wz
        rx = tx - (wy * iwz - wz * iwy) - dax * wx
        ry = ty - (wz * iwx - wx * iwz) - day * wy
        rz = tz - (wx * iwy - wy * iwx) - daz * wz
        if ext is not None:
            fx, fy, fz, ex, ey, ez = ext
            ax, ay, az = ax + fx, ay + fy, az + fz
            rx, ry, rz = rx + ex, ry + ey, rz + ez
        return (vx, vy, vz, ax / m, ay / m, az / m - g,
                0.5 * (qw * wx + qy * wz - qz * wy),
                0.5 * (qw * wy + qz * wx - qx * wz),
                0.5 * (qw * wz + qx * wy - qy * wx),
                -0.5 * (qx * wx + qy * wy + qz * wz),
                (b * rx + c * ry) / det, (c * rx + a * ry) / det, rz / d)

    def step(self, n: int = 1) -> None:
        """Advance n fixed RK4 steps of dt with the held wrench; disturbances held per step."""
        if self.batch == 1:
            self._step_one(n)
        else:
            self._step_batch(n)

    def _external(self) -> np.ndarray | None:
        if not self.disturbances.active:
            return None
        f_ext, tau_ext = self.disturbances.sample(self.t)
        return np.concatenate([f_ext, tau_ext], axis=1)

    def _step_one(self, n: int) -> None:
        """One vehicle: state columns as Python floats (numpy's per-call overhead would dominate)."""
        h, k, deriv = self.dt, self._k_one, self.derivative
        x = tuple(self.x[0].tolist())
        w = tuple(self._wrench[0].tolist())
        for _ in range(n):
            e = self._external()
            ext = None if e is None else tuple(e[0].tolist())
            k1 = deriv(x, w, ext, k)
            k2 = deriv(tuple(xi + 0.5 * h * di for xi, di in zip(x, k1)), w, ext, k)
            k3 = deriv(tuple(xi + 0.5 * h * di for xi, di in zip(x, k2)), w, ext, k)
            k4 = deriv(tuple(xi + h * di for xi, di in zip(x, k3)), w, ext, k)
            x = [xi + (h / 6.0) * (a1 + 2 * a2 + 2 * a3 + a4) for xi, a1, a2, a3, a4 in zip(x, k1, k2, k3, k4)]
            norm = (x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9]) ** 0.5
            x[6], x[7], x[8], x[9] = x[6] / norm, x[7] / norm, x[8] / norm, x[9] / norm
            x = tuple(x)
            self.t += h
        self.x[0] = x

    def _step_batch(self, n: int) -> None:
        """A batch: the same derivative on (B,) columns, the RK4 stages on one (13, B) array
        (a 500-run Monte Carlo spends most of its time here)."""
        h, k, deriv = self.dt, self._k_batch, self.derivative
        x = self.x.T.copy()
        w = tuple(self._wrench.T)
        for _ in range(n):
            e = self._external()
            ext = None if e is None else tuple(e.T)
            k1 = np.array(deriv(tuple(x), w, ext, k))
            k2 = np.array(deriv(tuple(x + (0.5 * h) * k1), w, ext, k))
            k3 = np.array(deriv(tuple(x + (0.5 * h) * k2), w, ext, k))
            k4 = np.array(deriv(tuple(x + h * k3), w, ext, k))
            x = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
            x[6:10] /= np.sqrt(np.sum(x[6:10] * x[6:10], axis=0))
            self.t += h
        self.x = x.T.copy()

    def true_state(self) -> Measurement:
        return Measurement.from_state_vector(self.t, self.x)

    def measure(self) -> Measurement:
        """The state as a sensor reports it (with the configured noise)."""
        return self.noise.apply(self.true_state())
