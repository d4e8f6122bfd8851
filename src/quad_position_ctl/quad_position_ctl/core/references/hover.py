"""Hold a fixed position and yaw."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import RefSample

from .base import REFERENCES, Reference


@REFERENCES.register
class Hover(Reference):
    name = 'hover'
    description = 'hold a fixed position and yaw'

    @dataclass
    class Params:
        position: tuple = param((0.0, 0.0, 1.0), 'hover position (m, world ENU)')
        yaw: float = param(0.0, 'hover yaw (rad)', -np.pi, np.pi)

    def sample(self, t: float) -> RefSample:
        z = np.zeros(3)
        return RefSample(t, np.array(self.p.position, float), z, z.copy(), self.p.yaw)
