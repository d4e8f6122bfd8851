"""Paper 000's reference (docs/papers.md §1.4, eq. 16): z = 0.1 t + 6, roll, pitch and yaw
20 deg sinusoids; x and y are not controlled."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import RefSample

from .base import REFERENCES, Reference


@REFERENCES.register
class Paper000(Reference):
    name = 'paper000'
    description = (
        'paper 000 eq. 16: z = 0.1 t + 6, roll/pitch/yaw = 20 deg sin(t/10 + 0, pi/3, pi/6); '
        'x, y are not controlled (reported as 0)'
    )

    @dataclass
    class Params:
        height: float = param(6.0, 'height at t = 0 (m)')
        climb_rate: float = param(0.1, 'vertical speed (m/s)')
        amplitude: float = param(float(np.radians(20.0)), 'angle amplitude (rad)', 0.0, 1.5)
        omega: float = param(0.1, 'angular frequency of the angle references (rad/s)', 0.0, 100.0)

    PHASES = (0.0, np.pi / 3, np.pi / 6)

    def angles(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(roll, pitch, yaw) and their first two derivatives."""
        a, w = self.p.amplitude, self.p.omega
        phase = w * t + np.array(self.PHASES)
        return a * np.sin(phase), a * w * np.cos(phase), -a * w * w * np.sin(phase)

    def sample(self, t: float) -> RefSample:
        ang, rate, acc = self.angles(t)
        pos = np.array([0.0, 0.0, self.p.height + self.p.climb_rate * t])
        vel = np.array([0.0, 0.0, self.p.climb_rate])
        return RefSample(
            t, pos, vel, np.zeros(3), float(ang[2]), float(rate[2]), float(acc[2]), float(ang[0]), float(ang[1])
        )
