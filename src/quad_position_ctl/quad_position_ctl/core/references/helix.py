"""A circle of radius r and period T through start, climbing at climb_rate (0: flat)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import RefSample

from .base import REFERENCES, Reference


@REFERENCES.register
class Helix(Reference):
    name = 'helix'
    description = 'circle of radius r and period T through start, climbing at climb_rate (0: a flat circle)'

    @dataclass
    class Params:
        start: tuple = param((0.0, 0.0, 1.0), 'position at t = 0; the centre is start - (radius, 0, 0) (m)')
        radius: float = param(1.0, 'radius (m)', 0.0)
        period: float = param(20.0, 'time per revolution (s)', 0.1)
        climb_rate: float = param(0.0, 'vertical speed (m/s)')
        ramp_s: float = param(4.0, 'time to ramp the angular speed up from zero (s); 0 = start at full speed', 0.0)
        yaw: float = param(0.0, 'yaw (rad)', -np.pi, np.pi)

    def _phase(self, t: float) -> tuple[float, float, float]:
        """Angle along the circle and its two derivatives; a quintic ramp keeps them continuous."""
        w = 2 * np.pi / self.p.period
        tr = self.p.ramp_s
        if tr <= 0 or t >= tr:
            # Past the ramp the phase is w(t - tr/2), continuing the ramp's integral.
            offset = w * tr / 2 if tr > 0 else 0.0
            return w * t - offset, w, 0.0
        s = t / tr
        # speed profile w * (10 s^3 - 15 s^4 + 6 s^5): rises smoothly from 0 to w.
        speed = w * (10 * s**3 - 15 * s**4 + 6 * s**5)
        accel = w * (30 * s**2 - 60 * s**3 + 30 * s**4) / tr
        angle = w * tr * (2.5 * s**4 - 3 * s**5 + s**6)
        return angle, speed, accel

    def sample(self, t: float) -> RefSample:
        a, da, dda = self._phase(t)
        r = self.p.radius
        c = np.array(self.p.start, float)
        ca, sa = np.cos(a), np.sin(a)
        pos = c + np.array([r * ca - r, r * sa, self.p.climb_rate * t])
        vel = np.array([-r * sa * da, r * ca * da, self.p.climb_rate])
        acc = np.array([-r * (ca * da * da + sa * dda), r * (-sa * da * da + ca * dda), 0.0])
        return RefSample(t, pos, vel, acc, self.p.yaw)
