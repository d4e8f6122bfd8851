"""Paper 001's mission substitute (docs/papers.md §2.6): curved climb, semi-rectangle at
1.5 m, descent, hover; quintic blends between the legs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.state import RefSample

from .base import REFERENCES, Reference


def _quintic(tau: float) -> tuple[float, float, float]:
    """s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on [0, 1] and its first two derivatives."""
    tau = min(max(tau, 0.0), 1.0)
    return (
        10 * tau**3 - 15 * tau**4 + 6 * tau**5,
        30 * tau**2 - 60 * tau**3 + 30 * tau**4,
        60 * tau - 180 * tau**2 + 120 * tau**3,
    )


@REFERENCES.register
class Paper001(Reference):
    name = 'paper001'
    description = (
        'paper 001 mission substitute (docs/papers.md §2.6): curved climb 0-20 s, three 10 s legs of a '
        'semi-rectangle at 1.5 m, descent 50-60 s, hover to the end'
    )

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
