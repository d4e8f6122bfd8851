"""Jump from start to end at t_step, with zero derivatives: a true step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import RefSample

from .base import REFERENCES, Reference


@REFERENCES.register
class Step(Reference):
    name = 'step'
    description = 'jump from start to end at t_step (derivatives zero: a true step)'

    @dataclass
    class Params:
        start: tuple = param((0.0, 0.0, 1.0), 'position before the step (m)')
        end: tuple = param((1.0, 0.0, 1.0), 'position after the step (m)')
        t_step: float = param(1.0, 'step time (s)', 0.0)
        yaw: float = param(0.0, 'yaw (rad)', -np.pi, np.pi)

    def sample(self, t: float) -> RefSample:
        pos = np.array(self.p.end if t >= self.p.t_step else self.p.start, float)
        z = np.zeros(3)
        return RefSample(t, pos, z, z.copy(), self.p.yaw)
