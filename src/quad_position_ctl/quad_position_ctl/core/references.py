"""Reference trajectories with analytic first and second derivatives.

Each reference is selected by name (REFERENCES) and configured by its Params dataclass, so the
position node can declare its fields as ROS parameters.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_msgs_util.core.params import Registry, build, param
from quad_msgs_util.core.state import RefSample


REFERENCES = Registry('reference')


class Reference:
    name = ''
    description = ''
    Params: type

    def __init__(self, params: object) -> None:
        self.p = params

    def sample(self, t: float) -> RefSample:
        raise NotImplementedError


def make_reference(name: str, values: dict | None = None) -> Reference:
    cls = REFERENCES.get_class(name)
    return cls(build(cls.Params, values, prefix=f'{name}.'))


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


@REFERENCES.register
class Paper002(Reference):
    name = 'paper002'
    description = ('paper 002 experiment substitute (papers.md 3.5): x = y = 2 - 2 cos(2 pi t / T), '
                   'z = z0 + 0.5 - 0.5 cos(2 pi t / T), yaw 0')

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
