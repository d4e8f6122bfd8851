"""What controllers see of the vehicle: one measured (or true) state, batched."""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .rotations import body_rates_to_euler_rates, quat_to_euler, quat_to_rotmat


@dataclass
class Measurement:
    """A vehicle state as the controllers use it; every array has a leading batch axis B.

    position, velocity: world ENU (m, m/s); quat: body->world (x, y, z, w); omega: body FLU rates
    (rad/s). Derived on first use (a node receives more odometry than it uses): rotmat, euler
    (roll, pitch, yaw) and euler_rates (ZYX angle rates).
    """

    t: float
    position: np.ndarray
    velocity: np.ndarray
    quat: np.ndarray
    omega: np.ndarray

    @functools.cached_property
    def rotmat(self) -> np.ndarray:
        return quat_to_rotmat(self.quat)

    @functools.cached_property
    def euler(self) -> np.ndarray:
        return quat_to_euler(self.quat)

    @functools.cached_property
    def euler_rates(self) -> np.ndarray:
        return body_rates_to_euler_rates(self.euler, self.omega)

    @property
    def batch(self) -> int:
        return self.position.shape[0]

    def is_finite(self) -> np.ndarray:
        """Per batch row: every field finite (a NaN measurement must never be integrated)."""
        parts = [self.position, self.velocity, self.quat, self.omega]
        return np.all(np.concatenate([np.isfinite(p) for p in parts], axis=-1), axis=-1)

    @classmethod
    def from_state_vector(cls, t: float, x: np.ndarray) -> Measurement:
        """From the plant's state rows [p(3), v(3), q(4), omega(3)] (copied once; the fields are
        views of that copy)."""
        x = x.copy()
        return cls(t, x[:, 0:3], x[:, 3:6], x[:, 6:10], x[:, 10:13])


@dataclass
class RefSample:
    """Desired position/velocity/acceleration (world ENU) and yaw with its rates, at time t.

    roll and pitch are prescribed only by references that fly attitude directly (paper 000
    tracks z, roll, pitch and yaw; docs/papers.md §1.4); every other reference leaves them 0 and the
    position controllers compute their own."""

    t: float
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    yaw: float = 0.0
    yaw_rate: float = 0.0
    yaw_acceleration: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0

    def is_finite(self) -> bool:
        return bool(
            np.all(
                np.isfinite(
                    np.concatenate(
                        [
                            self.position,
                            self.velocity,
                            self.acceleration,
                            [self.yaw, self.yaw_rate, self.yaw_acceleration, self.roll, self.pitch],
                        ]
                    )
                )
            )
        )


def resting_on_ground(meas: Measurement, height_m: float, speed_m_s: float) -> bool:
    """The first vehicle of meas is at or below height_m (z, world ENU) and slower than
    speed_m_s vertically: landed (docs/failsafes.md)."""
    return bool(meas.position[0, 2] <= height_m and abs(meas.velocity[0, 2]) < speed_m_s)
