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


def _quintic(tau: float) -> tuple[float, float, float]:
    """s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1] and its first two derivatives."""
    tau = min(max(tau, 0.0), 1.0)
    return (10 * tau**3 - 15 * tau**4 + 6 * tau**5, 30 * tau**2 - 60 * tau**3 + 30 * tau**4,
            60 * tau - 180 * tau**2 + 120 * tau**3)


@REFERENCES.register
class Paper001(Reference):
    name = 'paper001'
    description = ('paper 001 mission substitute (papers.md 2.6): curved climb 0-20 s, three 10 s legs of a '
                   'semi-rectangle at 1.5 m, descent 50-60 s, hover to the end')

    @dataclass
    class Params:
        base_height: float = param(0.5, 'start and end height (m)')
        climb: float = param(1.0, 'climb of part A (m)', 0.0)
        side: float = param(2.0, 'side of the semi-rectangle (m)', 0.0)

    def sample(self, t: float) -> RefSample:
        p = self.p
        z0, top, d = p.base_height, p.base_height + p.climb, p.side
        pos, vel, acc = np.zeros(3), np.zeros(3), np.zeros(3)
        if t < 20.0:
            w = np.pi / 20.0
            pos[:2] = [0.5 * d * np.sin(w * t), 0.5 * d * (1 - np.cos(w * t))]
            vel[:2] = [0.5 * d * w * np.cos(w * t), 0.5 * d * w * np.sin(w * t)]
            acc[:2] = [-0.5 * d * w * w * np.sin(w * t), 0.5 * d * w * w * np.cos(w * t)]
            s, ds, dds = _quintic(t / 20.0)
            pos[2], vel[2], acc[2] = z0 + p.climb * s, p.climb * ds / 20.0, p.climb * dds / 400.0
        elif t < 50.0:
            corners = [(0.0, d), (-d, d), (-d, 0.0), (0.0, 0.0)]
            leg = min(int((t - 20.0) // 10.0), 2)
            a, b = np.array(corners[leg]), np.array(corners[leg + 1])
            s, ds, dds = _quintic((t - 20.0 - 10.0 * leg) / 10.0)
            pos[:2] = a + (b - a) * s
            vel[:2] = (b - a) * ds / 10.0
            acc[:2] = (b - a) * dds / 100.0
            pos[2] = top
        else:
            s, ds, dds = _quintic((t - 50.0) / 10.0)
            pos[2], vel[2], acc[2] = top - p.climb * s, -p.climb * ds / 10.0, -p.climb * dds / 100.0
        return RefSample(t, pos, vel, acc, 0.0)


@REFERENCES.register
class Paper000(Reference):
    name = 'paper000'
    description = ('paper 000 eq. 16: z = 0.1 t + 6, roll/pitch/yaw = 20 deg sin(t/10 + 0, pi/3, pi/6); '
                   'x, y are not controlled (reported as 0)')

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
        return RefSample(t, pos, vel, np.zeros(3), float(ang[2]), float(rate[2]), float(acc[2]),
                         float(ang[0]), float(ang[1]))


@REFERENCES.register
class Paper003(Reference):
    name = 'paper003'
    description = ('paper 003 substitute (papers.md 4.5): xi_d = (sin 0.5t, cos 0.5t, 1 + 0.2t), '
                   'yaw 0.2 sin 0.5t')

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
