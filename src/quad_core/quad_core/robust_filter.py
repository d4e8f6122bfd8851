"""Paper 002's robust filter compensator, shared by its position and attitude loops.

u^RC = -F(s) q with F(s) = f g / ((s + f)(s + g)) and q = y_ddot / b^N - u, realised without
accelerations (docs/papers.md §3.3, checked there analytically):
    z1' = -g z1 - g^2 y + b^N u,   z2' = -f z2 + (f + g) y + z1,   u^RC = f g (z2 - y) / b^N
"b^N u" is whatever drives y_ddot through the nominal model (b_z^N u_z - g for height).
Forward Euler at the loop rate (f T <= 0.3 on every channel of Table 1).
"""

from __future__ import annotations

import numpy as np


class RobustFilter:
    """Per-channel filter states z1, z2 (arrays of any shape, one column per channel)."""

    def __init__(self, f: np.ndarray, g: np.ndarray, b: np.ndarray, period: float) -> None:
        self.f, self.g, self.b, self.period = f, g, b, period

    def reset(self, y: np.ndarray, bu: np.ndarray) -> None:
        """Steady state for output y under drive bu (u^RC = 0 there)."""
        self.z1 = (-self.g * self.g * y + bu) / self.g
        self.z2 = ((self.f + self.g) * y + self.z1) / self.f

    def output(self, y: np.ndarray) -> np.ndarray:
        """u^RC for the current states and output y."""
        return self.f * self.g * (self.z2 - y) / self.b

    def step(self, y: np.ndarray, bu: np.ndarray) -> None:
        """Advance one period with output y and the drive bu the plant really received."""
        f, g, z1 = self.f, self.g, self.z1
        self.z1 = z1 + self.period * (-g * z1 - g * g * y + bu)
        self.z2 = self.z2 + self.period * (-f * self.z2 + (f + g) * y + z1)
