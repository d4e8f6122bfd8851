"""Paper 003's substitute (docs/papers.md §4.5): a climbing circle, yaw 0.2 sin 0.5t."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import RefSample

from .base import REFERENCES, Reference


@REFERENCES.register
class Paper003(Reference):
    name = 'paper003'
    description = 'paper 003 substitute (docs/papers.md §4.5): xi_d = (sin 0.5t, cos 0.5t, 1 + 0.2t), yaw 0.2 sin 0.5t'

    @dataclass
    class Params:
        radius: float = param(1.0, 'horizontal radius (m)', 0.0)
        omega: float = param(0.5, 'angular frequency (rad/s)', 0.0, 100.0)
        height: float = param(1.0, 'height at t = 0 (m)')
        climb_rate: float = param(0.2, 'vertical speed (m/s)')
        yaw_amplitude: float = param(0.2, 'yaw amplitude (rad)', 0.0, 3.0)

    def sample(self, t: float) -> RefSample:
        r, w = self.p.radius, self.p.omega
        s, c = np.sin(w * t), np.cos(w * t)
        pos = np.array([r * s, r * c, self.p.height + self.p.climb_rate * t])
        vel = np.array([r * w * c, -r * w * s, self.p.climb_rate])
        acc = np.array([-r * w * w * s, -r * w * w * c, 0.0])
        a = self.p.yaw_amplitude
        return RefSample(t, pos, vel, acc, a * s, a * w * c, -a * w * w * s)
