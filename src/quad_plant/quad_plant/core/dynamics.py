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

from collections.abc import Sequence

import numpy as np

from quad_core.mixer import Mixer
from quad_core.rotations import euler_to_quat
from quad_core.state import Measurement
from quad_core.vehicles import Vehicle

from .disturbances import DisturbanceParams, Disturbances, MeasurementNoise, NoiseParams, RowNormals
from .ground import Ground, GroundParams

STATE_SIZE = 13


def _generators(seed: int | Sequence[int], batch: int) -> tuple[RowNormals, RowNormals]:
    """The disturbance and the noise generators of one seed, or of one seed per row."""
    seeds = [seed] if np.ndim(seed) == 0 else [int(s) for s in seed]
    if len(seeds) not in (1, batch):
        raise ValueError(f'{len(seeds)} seeds for a batch of {batch}')
    pairs = [np.random.SeedSequence(int(s)).spawn(2) for s in seeds]
    # SFC64 for the sensor noise, drawn 12 x B normals per sample: 25 % cheaper than the
    # default PCG64 (measured 57 against 78 us per sample of 500 rows).
    return (
        RowNormals([np.random.default_rng(p[0]) for p in pairs]),
        RowNormals([np.random.Generator(np.random.SFC64(p[1])) for p in pairs]),
    )


class QuadrotorPlant:
    """A batch of B quadrotors integrated in lockstep (B = 1 for one vehicle)."""

    def __init__(
        self,
        vehicles: Vehicle | Sequence[Vehicle],
        batch: int | None = None,
        dt: float = 1e-3,
        disturbance: DisturbanceParams | None = None,
        noise: NoiseParams | None = None,
        seed: int | Sequence[int] = 0,
        disturbance_overrides: dict | None = None,
        ground: GroundParams | None = None,
    ) -> None:
        """ground: a plane at z = 0 with contact and crashes (ground.py); None or disabled: free
        space, as the papers fly. seed: one seed for the whole batch, or one per row (a row's
        disturbances and noise then do not depend on the other rows)."""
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
        self.mixer = Mixer(vehicles)
        self.direct = np.array([v.actuator == 'wrench' for v in vehicles])
        self.any_direct = bool(self.direct.any())
        disturbance_rng, noise_rng = _generators(seed, b)
        self.disturbances = Disturbances(
            disturbance or DisturbanceParams(),
            b,
            disturbance_rng,
            self.mass,
            np.stack([np.diag(i) for i in self.inertia]),
            **(disturbance_overrides or {}),
        )
        self.noise = MeasurementNoise(noise or NoiseParams(), noise_rng)
        self.t = 0.0
        # Stored as (13, B) columns, the layout the batch integrator works in; x is its (B, 13) view.
        self._xt = np.zeros((STATE_SIZE, b))
        self._xt[9] = 1.0
        self.rotor_thrusts = np.zeros((b, 4))
        self._wrench = np.zeros((b, 4))
        self._k_one = self._columns(True) if b == 1 else None
        self._k_batch = self._columns(False)
        self.ground = Ground(ground, b) if ground is not None and ground.enabled else None

    @property
    def x(self) -> np.ndarray:
        """State rows [p, v, q, omega] (B, 13); a view, so writing into it sets the state."""
        return self._xt.T

    def reset(
        self, position: np.ndarray, yaw: float | np.ndarray = 0.0, velocity: np.ndarray | None = None, t: float = 0.0
    ) -> None:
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

        The mixer (quad_core.mixer) turns u into rotor thrusts within their limits; the plant
        applies the wrench the rotors really produce, and returns it."""
        u = np.asarray(u, float).reshape(self.batch, 4)
        f = self.mixer.rotor_thrusts(u)
        self.rotor_thrusts = f
        w = self.mixer.wrench(f)
        if self.any_direct:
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
        """Per-vehicle constants of the derivative as columns: Python floats for B = 1, (B,)
        arrays otherwise. Drag per unit mass, and the inverse of I = [[a, -c, 0], [-c, b, 0],
        [0, 0, d]] (principal axes plus paper 001's x-y product) as its four entries."""
        a, b, c, d = self._inertia_terms
        det = a * b - c * c
        dl = self._drag_lin / self.mass
        cols = (a, b, c, d, b / det, c / det, a / det, 1.0 / d, *dl, *self._drag_ang)
        return tuple(float(v[0]) for v in cols) if batch_one else cols

    def _inputs(self, wrench: tuple, ext: tuple | None, batch_one: bool) -> tuple:
        """What the derivative needs of the held wrench and the external force and torque,
        folded once per step: 2 T/m, the vertical specific force T/m + f_z/m - g, the other
        external specific forces, and the total torques."""
        thrust, tx, ty, tz = wrench
        m, g = (float(self.mass[0]), float(self.gravity[0])) if batch_one else (self.mass, self.gravity)
        if ext is None:
            return 2.0 * thrust / m, 0.0, 0.0, thrust / m - g, tx, ty, tz
        fx, fy, fz, ex, ey, ez = ext
        return 2.0 * thrust / m, fx / m, fy / m, (thrust + fz) / m - g, tx + ex, ty + ey, tz + ez

    @staticmethod
    def derivative(x: tuple, inputs: tuple, k: tuple) -> tuple:
        """x' of the equations in the module docstring, on state columns (inputs: _inputs).

        Every argument is a tuple of columns that are either Python floats (one vehicle) or (B,)
        arrays (a batch): the same arithmetic serves both, and for one vehicle it avoids numpy's
        per-call overhead, which would otherwise dominate a 1 kHz lockstep loop. Terms that do
        not change within a step are folded by _inputs and _columns (the derivative runs four
        times per step)."""
        _, _, _, vx, vy, vz, qx, qy, qz, qw, wx, wy, wz = x
        t2, fx, fy, fz, tx, ty, tz = inputs
        a, b, c, d, ia, ic, ib, id_, dlx, dly, dlz, dax, day, daz = k
        # R e3 T / m - D v / m + f / m - g e3, the third column of R written in q.
        ax = t2 * (qx * qz + qw * qy) - dlx * vx + fx
        ay = t2 * (qy * qz - qw * qx) - dly * vy + fy
        az = fz - t2 * (qx * qx + qy * qy) - dlz * vz
        iwx, iwy, iwz = a * wx - c * wy, b * wy - c * wx, d * wz
        rx = tx - (wy * iwz - wz * iwy) - dax * wx
        ry = ty - (wz * iwx - wx * iwz) - day * wy
        rz = tz - (wx * iwy - wy * iwx) - daz * wz
        hx, hy, hz = 0.5 * wx, 0.5 * wy, 0.5 * wz
        return (
            vx,
            vy,
            vz,
            ax,
            ay,
            az,
            qw * hx + qy * hz - qz * hy,
            qw * hy + qz * hx - qx * hz,
            qw * hz + qx * hy - qy * hx,
            -(qx * hx + qy * hy + qz * hz),
            ia * rx + ic * ry,
            ic * rx + ib * ry,
            id_ * rz,
        )

    def step(self, n: int = 1) -> None:
        """Advance n fixed RK4 steps of dt with the held wrench; disturbances held per step."""
        if self.batch == 1:
            self._step_one(n)
        else:
            self._step_batch(n)

    def _external(self) -> tuple[np.ndarray, np.ndarray] | None:
        """(force, torque) rows acting now; the same object while they stay constant."""
        return self.disturbances.sample(self.t) if self.disturbances.active else None

    def _step_one(self, n: int) -> None:
        """One vehicle: state columns as Python floats (numpy's per-call overhead would dominate)."""
        h, k, deriv = self.dt, self._k_one, self.derivative
        ground = self.ground
        if ground is not None and ground.crashed[0]:
            self.t += n * h
            return
        x = tuple(self.x[0].tolist())
        w = tuple(self._wrench[0].tolist())
        for i in range(n):
            e = self._external()
            u = self._inputs(w, None if e is None else (*e[0][0].tolist(), *e[1][0].tolist()), True)
            k1 = deriv(x, u, k)
            k2 = deriv(tuple(xi + 0.5 * h * di for xi, di in zip(x, k1)), u, k)
            k3 = deriv(tuple(xi + 0.5 * h * di for xi, di in zip(x, k2)), u, k)
            k4 = deriv(tuple(xi + h * di for xi, di in zip(x, k3)), u, k)
            x = [xi + (h / 6.0) * (a1 + 2 * a2 + 2 * a3 + a4) for xi, a1, a2, a3, a4 in zip(x, k1, k2, k3, k4)]
            norm = (x[6] * x[6] + x[7] * x[7] + x[8] * x[8] + x[9] * x[9]) ** 0.5
            x[6], x[7], x[8], x[9] = x[6] / norm, x[7] / norm, x[8] / norm, x[9] / norm
            self.t += h
            if ground is not None and x[2] < 0.0:
                self.x[0] = x
                ground.touch(self._xt, self.t)
                if ground.crashed[0]:
                    self.t += (n - 1 - i) * h  # the rest of the stretch: nothing moves
                    return
                x = self.x[0].tolist()
            x = tuple(x)
        self.x[0] = x

    def _step_batch(self, n: int) -> None:
        """A batch: the same derivative on (B,) columns, the RK4 stages on one (13, B) array
        (a 500-run Monte Carlo spends most of its time here)."""
        h, k, deriv = self.dt, self._k_batch, self.derivative
        x = self._xt
        w = tuple(self._wrench.T)
        stage = np.empty_like(x)
        total = np.empty_like(x)
        u, last_ext = None, None
        for _ in range(n):
            e = self._external()
            if u is None or e is not last_ext:
                u, last_ext = self._inputs(w, None if e is None else (*e[0].T, *e[1].T), False), e
            # RK4 with the stage state and the weighted sum kept in two buffers.
            k1 = np.array(deriv(tuple(x), u, k))
            np.multiply(k1, 0.5 * h, out=stage)
            k2 = np.array(deriv(tuple(np.add(x, stage, out=stage)), u, k))
            np.add(k1, np.multiply(k2, 2.0, out=total), out=total)
            np.multiply(k2, 0.5 * h, out=stage)
            k3 = np.array(deriv(tuple(np.add(x, stage, out=stage)), u, k))
            total += 2.0 * k3
            np.multiply(k3, h, out=stage)
            total += np.array(deriv(tuple(np.add(x, stage, out=stage)), u, k))
            x = x + (h / 6.0) * total
            q = x[6:10]
            q /= np.sqrt(np.einsum('ib,ib->b', q, q))
            self.t += h
            if self.ground is not None:
                self.ground.hold_crashed(x)
                if x[2].min() < 0.0:
                    self.ground.touch(x, self.t)
        self._xt = x

    def true_state(self) -> Measurement:
        return Measurement.from_state_vector(self.t, self.x)

    def measure(self) -> Measurement:
        """The state as a sensor reports it (with the configured noise)."""
        return self.noise.apply(self.t, self._xt)
