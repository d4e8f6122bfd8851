"""Measurements to drive a controller or trigger without a plant: for the contract tests of
every registered part, and for anyone writing a new one (docs/architecture.md)."""

from __future__ import annotations

import numpy as np

from .rotations import euler_to_quat
from .state import Measurement


def hover_measurement(batch: int, z: float = 1.0) -> Measurement:
    """batch vehicles at rest, level, yaw 0, at (0, 0, z)."""
    pos = np.tile([0.0, 0.0, z], (batch, 1))
    quat = np.tile([0.0, 0.0, 0.0, 1.0], (batch, 1))
    zero = np.zeros((batch, 3))
    return Measurement(0.0, pos, zero.copy(), quat, zero.copy())


def perturbed_measurement(batch: int, seed: int = 0) -> Measurement:
    """batch vehicles near (0, 0, 1) with random tilts up to 0.2 rad, velocities and rates."""
    rng = np.random.default_rng(seed)
    euler = rng.uniform(-0.2, 0.2, (batch, 3))
    return Measurement(
        0.0,
        rng.normal(0, 0.5, (batch, 3)) + [0, 0, 1],
        rng.normal(0, 0.3, (batch, 3)),
        euler_to_quat(euler),
        rng.normal(0, 0.5, (batch, 3)),
    )
