"""Paper 002's experiment substitute (docs/papers.md §3.5): x = y = 2 - 2 cos(2 pi t / T),
z = z0 + 0.5 - 0.5 cos(2 pi t / T), yaw 0."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import RefSample

from .base import REFERENCES, Reference


@REFERENCES.register
class Paper002(Reference):
    name = 'paper002'
    description = (
        'paper 002 experiment substitute (docs/papers.md §3.5): x = y = 2 - 2 cos(2 pi t / T), '
        'z = z0 + 0.5 - 0.5 cos(2 pi t / T), yaw 0'
    )

    @dataclass
    class Params:
        amplitude_xy: float = param(2.0, 'longitudinal and lateral amplitude (m)', 0.0)
        amplitude_z: float = param(0.5, 'height amplitude (m)', 0.0)
        base_height: float = param(0.5, 'height at t = 0 (m)')
        period: float = param(50.0, 'period of every axis (s)', 0.1)

    def sample(self, t: float) -> RefSample:
        w = 2 * np.pi / self.p.period
        c, s = np.cos(w * t), np.sin(w * t)
        axy, az = self.p.amplitude_xy, self.p.amplitude_z
        pos = np.array([axy * (1 - c), axy * (1 - c), self.p.base_height + az * (1 - c)])
        vel = np.array([axy * w * s, axy * w * s, az * w * s])
        acc = np.array([axy * w * w * c, axy * w * w * c, az * w * w * c])
        return RefSample(t, pos, vel, acc, 0.0)
