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

from quad_core.compiled import kernel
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
        self._consts = self._constants()
        self._no_force = np.zeros((b, 3))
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

    def _constants(self) -> np.ndarray:
        """Per-vehicle constants of the derivative, (16, B): the inverse of I = [[a, -c, 0],
        [-c, b, 0], [0, 0, d]] (principal axes plus paper 001's x-y product) as its four entries
        after a, b, c, d, then drag per unit mass, angular drag, mass and gravity."""
        a, b, c, d = self._inertia_terms
        det = a * b - c * c
        dl = self._drag_lin / self.mass
        return np.array([a, b, c, d, b / det, c / det, a / det, 1.0 / d, *dl, *self._drag_ang, self.mass, self.gravity])

    def step(self, n: int = 1) -> None:
        """Advance n fixed RK4 steps of dt with the held wrench; disturbances held per step."""
        h, ground, xt = self.dt, self.ground, self._xt
        if ground is not None and ground.crashed.all():
            self.t += n * h  # nothing moves
            return
        if ground is None and not self.disturbances.active:
            rk4_columns(xt, self._wrench, self._no_force, self._no_force, self._consts, h, n)
            for _ in range(n):
                self.t += h
            return
        done = 0
        while done < n:
            e = self.disturbances.sample(self.t) if self.disturbances.active else None
            force, torque = (self._no_force, self._no_force) if e is None else e
            held = self.disturbances.held_steps(self.t, h, n - done) if e is not None else n - done
            self._advance(force, torque, held)
            done += held

    def _advance(self, force: np.ndarray, torque: np.ndarray, n: int) -> None:
        """n RK4 steps with force and torque held. Several steps go through one kernel call when
        nothing touches the ground on the way (the same arithmetic as one call per step, so the
        same numbers); else, or with a crashed row or one resting on the ground (z = 0, where
        the attempt would fail every time), step by step with contact after each."""
        h, ground, xt = self.dt, self.ground, self._xt
        if ground is None or (n > 1 and xt[2].min() > 0.0 and not ground.crashed.any()):
            before = xt.copy() if ground is not None else xt
            if rk4_columns(xt, self._wrench, force, torque, self._consts, h, n) >= 0.0 or ground is None:
                for _ in range(n):
                    self.t += h
                return
            xt[:] = before
        for _ in range(n):
            lowest = rk4_columns(xt, self._wrench, force, torque, self._consts, h, 1)
            self.t += h
            ground.hold_crashed(xt)
            if lowest < 0.0:
                ground.touch(xt, self.t)

    def true_state(self) -> Measurement:
        return Measurement.from_state_vector(self.t, self.x)

    def measure(self) -> Measurement:
        """The state as a sensor reports it (with the configured noise)."""
        return self.noise.apply(self.t, self._xt)


@kernel
def derivative(x: tuple, u: tuple, k: tuple) -> tuple:
    """x' of the equations in the module docstring for one vehicle, on floats: the state x (13),
    the inputs u folded once per step (2 T/m, the external specific forces f_x/m, f_y/m, the
    vertical specific force (T + f_z)/m - g, the total torques) and the constants k (the first
    14 rows of QuadrotorPlant._constants)."""
    _, _, _, vx, vy, vz, qx, qy, qz, qw, wx, wy, wz = x
    t2, fx, fy, fz, tx, ty, tz = u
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


@kernel
def _stage(x: tuple, h: float, d: tuple) -> tuple:
    """x + h d for 13-tuples (written out: numba builds tuples only from explicit elements)."""
    return (
        x[0] + h * d[0],
        x[1] + h * d[1],
        x[2] + h * d[2],
        x[3] + h * d[3],
        x[4] + h * d[4],
        x[5] + h * d[5],
        x[6] + h * d[6],
        x[7] + h * d[7],
        x[8] + h * d[8],
        x[9] + h * d[9],
        x[10] + h * d[10],
        x[11] + h * d[11],
        x[12] + h * d[12],
    )


@kernel
def _rk4_step(x: tuple, u: tuple, k: tuple, h: float) -> tuple:
    """One classical RK4 step of h from x, the quaternion renormalised after it."""
    k1 = derivative(x, u, k)
    k2 = derivative(_stage(x, 0.5 * h, k1), u, k)
    k3 = derivative(_stage(x, 0.5 * h, k2), u, k)
    k4 = derivative(_stage(x, h, k3), u, k)
    w = h / 6.0
    y = np.empty(13)
    for i in range(13):
        y[i] = x[i] + w * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i])
    norm = (y[6] * y[6] + y[7] * y[7] + y[8] * y[8] + y[9] * y[9]) ** 0.5
    return (y[0], y[1], y[2], y[3], y[4], y[5], y[6] / norm, y[7] / norm, y[8] / norm, y[9] / norm, y[10], y[11], y[12])


@kernel(signature='f8(f8[:, :], f8[:, :], f8[:, :], f8[:, :], f8[:, :], f8, i8)')
def rk4_columns(
    xt: np.ndarray, wrench: np.ndarray, force: np.ndarray, torque: np.ndarray, consts: np.ndarray, h: float, n: int
) -> float:
    """n RK4 steps of h for every column of the state xt (13, B), in place, with the wrench (B, 4)
    and the external force and torque (B, 3) held; returns the lowest altitude after any of them.
    One vehicle at a time: at the batch sizes here the arithmetic is cheaper than numpy's
    per-call overhead on whole rows."""
    lowest = np.inf
    for b in range(xt.shape[1]):
        c = consts[:, b]
        m, g, thrust = c[14], c[15], wrench[b, 0]
        u = (
            2.0 * thrust / m,
            force[b, 0] / m,
            force[b, 1] / m,
            (thrust + force[b, 2]) / m - g,
            wrench[b, 1] + torque[b, 0],
            wrench[b, 2] + torque[b, 1],
            wrench[b, 3] + torque[b, 2],
        )
        k = (c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10], c[11], c[12], c[13])
        col = xt[:, b]
        x = (col[0], col[1], col[2], col[3], col[4], col[5], col[6], col[7], col[8], col[9], col[10], col[11], col[12])
        for _ in range(n):
            x = _rk4_step(x, u, k, h)
            lowest = min(lowest, x[2])
        for i in range(13):
            col[i] = x[i]
    return lowest
