"""Seeded process disturbances and measurement noise (docs/papers.md §1.1, 2.6, 3.7, 4.1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.compiled import kernel
from quad_core.params import param
from quad_core.state import Measurement


@dataclass
class DisturbanceParams:
    """External force (world frame) and torque (body frame) acting on the vehicle."""

    force_std: float = param(0.0, 'std of the random force per world axis, held for hold_s (N)', 0.0)
    torque_std: float = param(0.0, 'std of the random torque per body axis, held for hold_s (N m)', 0.0)
    accel_std: tuple = param(
        (0.0, 0.0, 0.0), 'std of a random acceleration per world axis, held for hold_s (m/s^2)', 0.0
    )
    angular_accel_std: tuple = param(
        (0.0, 0.0, 0.0), 'std of a random angular acceleration per body axis, held for hold_s (rad/s^2)', 0.0
    )
    sine_accel: tuple = param((0.0, 0.0, 0.0), 'amplitude of a sinusoidal acceleration per world axis (m/s^2)', 0.0)
    sine_angular_accel: tuple = param(
        (0.0, 0.0, 0.0), 'amplitude of a sinusoidal angular acceleration per body axis (rad/s^2)', 0.0
    )
    sine_omega: float = param(1.0, 'angular frequency of the sinusoidal disturbances (rad/s)', 0.0, 1e4)
    sine_phase: tuple = param(
        (0.0, 1.5707963267948966, 0.0),
        'phase per axis of the sinusoidal disturbances (rad): sin, cos, sin',
        -10.0,
        10.0,
    )
    hold_s: float = param(0.01, 'zero-order-hold period of the random force and torque (s)', 1e-4)
    step_force: tuple = param((0.0, 0.0, 0.0), 'constant force switched on at step_force_time (N, world)')
    step_force_time: float = param(-1.0, 'onset of step_force (s of simulated time); negative = never')
    step_torque: tuple = param((0.0, 0.0, 0.0), 'constant torque switched on at step_torque_time (N m, body)')
    step_torque_time: float = param(-1.0, 'onset of step_torque (s of simulated time); negative = never')


@dataclass
class NoiseParams:
    """Gaussian measurement noise on what the plant reports (odometry)."""

    position_std: tuple = param((0.0, 0.0, 0.0), 'position noise std per world axis (m)', 0.0)
    velocity_std: float = param(0.0, 'velocity noise std (m/s)', 0.0)
    angle_std: float = param(0.0, 'attitude noise std per axis (rad)', 0.0)
    rate_std: float = param(0.0, 'body-rate noise std (rad/s)', 0.0)


class RowNormals:
    """Standard normals for a batch: from one generator shared by every row, or from one
    generator per row (a Monte Carlo's per-run seeds, so that a run's numbers do not depend on
    the rows flown beside it). For one row the two are the same numbers."""

    # Draws per row and call when each row has its own generator: one call per row would cost
    # more than the numbers themselves.
    ROW_BLOCK = 256

    def __init__(self, generators: list[np.random.Generator]) -> None:
        self.generators = generators
        self.shared = len(generators) == 1
        self._rows_block = np.empty((0, 0, 0))
        self._rows_next = 0

    def _check(self, batch: int) -> None:
        if batch != len(self.generators):
            raise ValueError(f'{len(self.generators)} random generators for a batch of {batch}')

    def rows(self, batch: int, width: int) -> np.ndarray:
        """(batch, width): a shared generator fills it row by row; per row each row's own next
        width numbers (drawn ROW_BLOCK at a time, which gives the same numbers)."""
        if self.shared:
            return self.generators[0].standard_normal((batch, width))
        self._check(batch)
        if self._rows_next >= self._rows_block.shape[1] or self._rows_block.shape[2] != width:
            self._rows_block = np.stack([g.standard_normal((self.ROW_BLOCK, width)) for g in self.generators])
            self._rows_next = 0
        out = self._rows_block[:, self._rows_next]
        self._rows_next += 1
        return out

    def columns(self, batch: int, *shape: int) -> np.ndarray:
        """(*shape, batch): for a shared generator in that order, per row each row's own."""
        if self.shared:
            return self.generators[0].standard_normal((*shape, batch))
        self._check(batch)
        rows = np.empty((batch, *shape))
        for row, g in zip(rows, self.generators):
            g.standard_normal(shape, out=row)
        # Contiguous columns: a sample of every row is then one stretch of memory for the noise
        # kernel, where a view would put each row's numbers a block apart.
        out = np.empty((*shape, batch))
        transpose_into(rows.reshape(batch, -1), out.reshape(-1, batch))
        return out


class Disturbances:
    """Force/torque disturbance generator for a batch of B vehicles.

    Step magnitudes and onsets may be given per batch row ((B, 3) and (B, 3)); a Monte Carlo draws
    them per run. The random part is resampled every hold_s and held (so it does not depend on
    the integrator step)."""

    def __init__(
        self,
        params: DisturbanceParams,
        batch: int,
        rng: np.random.Generator | RowNormals,
        mass: np.ndarray | None = None,
        inertia_diag: np.ndarray | None = None,
        step_force: np.ndarray | None = None,
        step_force_time: np.ndarray | None = None,
        step_torque: np.ndarray | None = None,
        step_torque_time: np.ndarray | None = None,
    ) -> None:
        self.p = params
        self.rng = rng if isinstance(rng, RowNormals) else RowNormals([rng])
        self.batch = batch
        self.step_force = np.broadcast_to(params.step_force if step_force is None else step_force, (batch, 3)).astype(
            float
        )
        self.step_force_time = np.broadcast_to(
            params.step_force_time if step_force_time is None else step_force_time, (batch, 3)
        ).astype(float)
        self.step_torque = np.broadcast_to(
            params.step_torque if step_torque is None else step_torque, (batch, 3)
        ).astype(float)
        self.step_torque_time = np.broadcast_to(
            params.step_torque_time if step_torque_time is None else step_torque_time, (batch, 3)
        ).astype(float)
        # A negative onset means the step never comes.
        self.step_force_time = np.where(self.step_force_time < 0, np.inf, self.step_force_time)
        self.step_torque_time = np.where(self.step_torque_time < 0, np.inf, self.step_torque_time)
        self._random = np.zeros((batch, 6))
        self._next_sample = 0.0
        self._held = 0
        self._steps_until = -np.inf
        # Accelerations (paper 000's d(t) acts on z'', phi'', ...) become forces and torques of
        # this vehicle's true mass and inertia.
        mass = np.ones(batch) if mass is None else np.asarray(mass, float)
        inertia_diag = np.ones((batch, 3)) if inertia_diag is None else np.asarray(inertia_diag, float)
        self._random_std = np.concatenate(
            [
                np.hypot(params.force_std, mass[:, None] * np.asarray(params.accel_std, float)),
                np.hypot(params.torque_std, inertia_diag * np.asarray(params.angular_accel_std, float)),
            ],
            axis=1,
        )
        self.random_on = bool(np.any(self._random_std > 0))
        self._sine = np.concatenate(
            [
                mass[:, None] * np.asarray(params.sine_accel, float),
                inertia_diag * np.asarray(params.sine_angular_accel, float),
            ],
            axis=1,
        )
        self.sine_on = bool(np.any(self._sine))
        self.active = bool(
            self.random_on
            or self.sine_on
            or np.any(self.step_force * np.isfinite(self.step_force_time))
            or np.any(self.step_torque * np.isfinite(self.step_torque_time))
        )

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(force (B,3) world N, torque (B,3) body N m) acting at time t."""
        if self.random_on:
            while t >= self._next_sample - 1e-12:
                self._random = self.rng.rows(self.batch, 6) * self._random_std
                # k hold_s rather than a running sum, which drifts off the grid over a long flight.
                self._held += 1
                self._next_sample = self._held * self.p.hold_s
                self._steps_until = -np.inf
        if not self.sine_on and t < self._steps_until:
            return self._cached
        random = self._random
        if self.sine_on:
            phase = self.p.sine_omega * t + np.asarray(self.p.sine_phase, float)
            random = random + self._sine * np.tile(np.sin(phase), 2)
        force = random[:, :3] + np.where(t >= self.step_force_time, self.step_force, 0.0)
        torque = random[:, 3:] + np.where(t >= self.step_torque_time, self.step_torque, 0.0)
        # Piecewise constant until the next resample or step onset: reuse it until then.
        onsets = np.concatenate([self.step_force_time.ravel(), self.step_torque_time.ravel()])
        later = onsets[onsets > t]
        self._steps_until = min(
            later.min() if len(later) else np.inf, self._next_sample - 1e-12 if self.random_on else np.inf
        )
        self._cached = (force, torque)
        return self._cached

    def held_steps(self, t: float, h: float, n: int) -> int:
        """How many of n steps of h from t (t included; t advanced as the plant advances it)
        get the sample of t, which ``sample(t)`` has just returned: 1 under a sinusoid, else
        until the next resample or step onset."""
        if self.sine_on:
            return 1
        held = 1
        t += h
        while held < n and t < self._steps_until:
            held += 1
            t += h
        return held


class MeasurementNoise:
    """Adds seeded Gaussian noise to a true state."""

    # Samples per draw: 16 x 500 rows x 12 normals stays in the L2 cache (measured 65 us per
    # sample of 500 rows, against 82 us with blocks of 256).
    BLOCK = 16

    def __init__(self, params: NoiseParams, rng: np.random.Generator | RowNormals) -> None:
        self.p = params
        self.rng = rng if isinstance(rng, RowNormals) else RowNormals([rng])
        self._block = np.empty((0, 12, 0))
        self._next = 0
        self.enabled = bool(
            np.any(np.asarray(params.position_std) != 0) or params.velocity_std or params.angle_std or params.rate_std
        )
        # Per state entry: the noise std and which of the 12 normals it takes (the quaternion's
        # 4 entries get 0 here and are rotated separately).
        position_std = np.broadcast_to(np.asarray(params.position_std, float), (3,))
        self._scale13 = np.array(
            [*position_std, *(params.velocity_std,) * 3, 0.0, 0.0, 0.0, 0.0, *(params.rate_std,) * 3], float
        )
        self._index13 = np.array([0, 1, 2, 3, 4, 5, 0, 0, 0, 0, 9, 10, 11])

    def _normals(self, batch: int) -> np.ndarray:
        """The next (12, batch) standard normals. Drawn BLOCK samples at a time, which yields the
        same numbers as one draw per call (the generator fills arrays in order) at a fraction of
        the per-call overhead."""
        if self._next >= len(self._block) or self._block.shape[2] != batch:
            # A generator per row pays one call per row and block: longer blocks amortise it.
            block = self.BLOCK if self.rng.shared else RowNormals.ROW_BLOCK
            self._block = self.rng.columns(batch, block, 12)
            self._next = 0
        z = self._block[self._next]
        self._next += 1
        return z

    def apply(self, t: float, xt: np.ndarray) -> Measurement:
        """The measurement of the true state columns xt = [p, v, q, omega] (13, B) at time t.
        Works on columns (contiguous rows of B) and transposes once at the end."""
        p = self.p
        if not self.enabled:
            return Measurement.from_state_vector(t, xt.T)
        z = self._normals(xt.shape[1])
        noisy = np.empty_like(xt)
        noisy_columns(xt, z, self._scale13, self._index13, 0.5 * p.angle_std, noisy)
        return Measurement.from_state_vector(t, noisy.T)


@kernel(signature='void(f8[:, :], f8[:, :])')
def transpose_into(src: np.ndarray, dst: np.ndarray) -> None:
    """dst = src.T for src (B, N), in tiles that stay in the cache (a plain strided copy misses
    on every element of one side)."""
    rows, cols = src.shape
    for i0 in range(0, rows, 32):
        for j0 in range(0, cols, 32):
            for i in range(i0, min(i0 + 32, rows)):
                for j in range(j0, min(j0 + 32, cols)):
                    dst[j, i] = src[i, j]


@kernel(signature='void(f8[:, :], f8[:, :], f8[:], i8[:], f8, f8[:, :])')
def noisy_columns(
    xt: np.ndarray, z: np.ndarray, scale: np.ndarray, index: np.ndarray, half_angle_std: float, noisy: np.ndarray
) -> None:
    """The state columns xt (13, B) with noise, into noisy: entry i gets scale[i] times the normal
    z[index[i]] (z is (12, B)), except the quaternion, which is rotated by the noise vector a =
    2 half_angle_std z[6:9] instead: q (x) [sin(|a|/2) a/|a|, cos(|a|/2)], to second order in |a|
    (< 1e-3 rad here, so exact to 1e-10) without trigonometry: with h = a/2 and
    c = 1 - |h|^2/2, the product is [c q_v + q_w h + q_v x h, c q_w - q_v . h]."""
    for b in range(xt.shape[1]):
        for i in range(13):
            noisy[i, b] = xt[i, b] + scale[i] * z[index[i], b]
        h0, h1, h2 = z[6, b] * half_angle_std, z[7, b] * half_angle_std, z[8, b] * half_angle_std
        qx, qy, qz, qw = xt[6, b], xt[7, b], xt[8, b], xt[9, b]
        c = 1.0 - 0.5 * (h0 * h0 + h1 * h1 + h2 * h2)
        noisy[6, b] = c * qx + qw * h0 + (qy * h2 - qz * h1)
        noisy[7, b] = c * qy + qw * h1 + (qz * h0 - qx * h2)
        noisy[8, b] = c * qz + qw * h2 + (qx * h1 - qy * h0)
        noisy[9, b] = c * qw - (qx * h0 + qy * h1 + qz * h2)
