"""6-DOF rigid-body quadrotor with a rotor mixer, fixed-step RK4, zero-order-hold inputs.

State rows x = [p (3, world ENU), v (3, world), q (4, body->world, x y z w), omega (3, body FLU)].
Equations (Newton-Euler, the common form of papers 001 eq.1-2, 002 eq.1, 003 eq.1-4):
    p' = v
    m v' = R e3 T - D_lin v + F_ext - m g e3
    q' = 1/2 q (x) [omega, 0]
    I omega' = tau - omega x I omega - D_ang omega + tau_ext
T and tau are what the rotors deliver after the mixer clips each rotor to [0, rotor_max].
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
        seeds = np.random.SeedSequence(seed).spawn(2)
        self.disturbances = Disturbances(disturbance or DisturbanceParams(), b,
                                         np.random.default_rng(seeds[0]), **(disturbance_overrides or {}))
        self.noise = MeasurementNoise(noise or NoiseParams(), np.random.default_rng(seeds[1]))
        self.t = 0.0
        self.x = np.zeros((b, STATE_SIZE))
        self.x[:, 9] = 1.0
        self.rotor_thrusts = np.zeros((b, 4))
        self._wrench = np.zeros((b, 4))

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

        The mixer turns u into rotor thrusts, clips each to [0, rotor_max], and the plant applies
        the wrench those rotors really produce; returns that wrench."""
        u = np.asarray(u, float).reshape(self.batch, 4)
        f = np.einsum('bij,bj->bi', self.alloc_inv, u)
        f = np.clip(f, 0.0, self.rotor_max[:, None])
        self.rotor_thrusts = f
        w = np.einsum('bij,bj->bi', self.alloc, f)
        w[:, 0] *= self.thrust_gain
        w[:, 1:] *= self.torque_gain
        self._wrench = w
        return w

    @property
    def applied_wrench(self) -> np.ndarray:
        return self._wrench

    def derivative(self, x: np.ndarray, wrench: np.ndarray, f_ext: np.ndarray | None,
                   tau_ext: np.ndarray | None) -> np.ndarray:
        """x' of the equations in the module docstring.

        Written component by component: for B = 1 the cost is numpy's per-call overhead, and this
        form makes a few dozen calls instead of hundreds (the lockstep runs 1000 steps per second)."""
        vx, vy, vz = x[:, 3], x[:, 4], x[:, 5]
        qx, qy, qz, qw = x[:, 6], x[:, 7], x[:, 8], x[:, 9]
        wx, wy, wz = x[:, 10], x[:, 11], x[:, 12]
        thrust = wrench[:, 0]
        dl = self._drag_lin
        dx = np.empty_like(x)
        dx[:, 0:3] = x[:, 3:6]
        m = self.mass
        ax = (2 * (qx * qz + qw * qy) * thrust - dl[0] * vx)
        ay = (2 * (qy * qz - qw * qx) * thrust - dl[1] * vy)
        az = ((1 - 2 * (qx * qx + qy * qy)) * thrust - dl[2] * vz)
        if f_ext is not None:
            ax = ax + f_ext[:, 0]
            ay = ay + f_ext[:, 1]
            az = az + f_ext[:, 2]
        dx[:, 3] = ax / m
        dx[:, 4] = ay / m
        dx[:, 5] = az / m - self.gravity
        dx[:, 6] = 0.5 * (qw * wx + qy * wz - qz * wy)
        dx[:, 7] = 0.5 * (qw * wy + qz * wx - qx * wz)
        dx[:, 8] = 0.5 * (qw * wz + qx * wy - qy * wx)
        dx[:, 9] = -0.5 * (qx * wx + qy * wy + qz * wz)
        # I = [[a, -c, 0], [-c, b, 0], [0, 0, d]] (principal axes plus the x-y product, paper 001).
        a, b, c, d = self._inertia_terms
        iwx, iwy, iwz = a * wx - c * wy, b * wy - c * wx, d * wz
        da = self._drag_ang
        rx = wrench[:, 1] - (wy * iwz - wz * iwy) - da[0] * wx
        ry = wrench[:, 2] - (wz * iwx - wx * iwz) - da[1] * wy
        rz = wrench[:, 3] - (wx * iwy - wy * iwx) - da[2] * wz
        if tau_ext is not None:
            rx = rx + tau_ext[:, 0]
            ry = ry + tau_ext[:, 1]
            rz = rz + tau_ext[:, 2]
        det = a * b - c * c
        dx[:, 10] = (b * rx + c * ry) / det
        dx[:, 11] = (c * rx + a * ry) / det
        dx[:, 12] = rz / d
        return dx

    def step(self, n: int = 1) -> None:
        """Advance n fixed RK4 steps of dt with the held wrench; disturbances held per step."""
        h = self.dt
        for _ in range(n):
            if self.disturbances.active:
                f_ext, tau_ext = self.disturbances.sample(self.t)
            else:
                f_ext = tau_ext = None
            x, w = self.x, self._wrench
            k1 = self.derivative(x, w, f_ext, tau_ext)
            k2 = self.derivative(x + 0.5 * h * k1, w, f_ext, tau_ext)
            k3 = self.derivative(x + 0.5 * h * k2, w, f_ext, tau_ext)
            k4 = self.derivative(x + h * k3, w, f_ext, tau_ext)
            x = x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
            x[:, 6:10] /= np.linalg.norm(x[:, 6:10], axis=1, keepdims=True)
            self.x = x
            self.t += h

    def true_state(self) -> Measurement:
        return Measurement.from_state_vector(self.t, self.x)

    def measure(self) -> Measurement:
        """The state as a sensor reports it (with the configured noise)."""
        return self.noise.apply(self.true_state())
