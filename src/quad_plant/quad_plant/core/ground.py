"""The ground: a plane at z = 0 (world ENU, z up) the vehicle rests on, takes off from and lands
on, and a crash detector (docs/failsafes.md, "Ground").

Contact is resolved after each physics step: a vehicle below the plane is put back on it at
rest (no sinking, no bounce, no sliding: velocity and body rates zero, roll and pitch levelled,
yaw kept). A touchdown faster than ``crash_speed`` or more tilted than ``crash_tilt`` is a crash:
the vehicle lies where it touched and is no longer integrated.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from quad_core.params import param


@dataclass
class GroundParams:
    enabled: bool = param(True, 'a ground at z = 0: the vehicle rests on it, lands and takes off (false: free space)')
    crash_speed: float = param(2.0, 'a touchdown faster than this is a crash (m/s, vertical)', 0.0, 1e3)
    crash_tilt: float = param(1.0, 'a touchdown more tilted than this is a crash (rad)', 0.0, 3.1416)


@dataclass
class Crash:
    t: float  # s of simulated time
    speed: float  # vertical touchdown speed (m/s)
    tilt: float  # rad


class Ground:
    """Contact and crashes of a batch of B vehicles; works on the plant's (13, B) state columns."""

    def __init__(self, params: GroundParams, batch: int) -> None:
        self.p = params
        self.crashed = np.zeros(batch, bool)
        self.crashes: dict[int, Crash] = {}
        self.frozen = np.zeros((13, batch))

    def touch(self, xt: np.ndarray, t: float) -> None:
        """Resolve contact in place for the rows of xt (13, B) below the plane."""
        below = (xt[2] < 0.0) & ~self.crashed
        if not below.any():
            return
        qx, qy, qz, qw = xt[6:10]
        tilt = np.arccos(np.clip(1.0 - 2.0 * (qx * qx + qy * qy), -1.0, 1.0))
        speed = -xt[5]
        crash = below & ((speed > self.p.crash_speed) | (tilt > self.p.crash_tilt))
        for row in np.flatnonzero(crash):
            self.crashes[int(row)] = Crash(t, float(speed[row]), float(tilt[row]))
        xt[2, below] = 0.0
        xt[3:6, below] = 0.0
        xt[10:13, below] = 0.0
        rest = below & ~crash
        # Level on the ground, heading kept: the yaw-only quaternion of the current attitude.
        yaw = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        xt[6, rest], xt[7, rest] = 0.0, 0.0
        xt[8, rest], xt[9, rest] = np.sin(0.5 * yaw[rest]), np.cos(0.5 * yaw[rest])
        self.crashed |= crash
        self.frozen[:, crash] = xt[:, crash]

    def hold_crashed(self, xt: np.ndarray) -> None:
        """Crashed rows keep the state they crashed in."""
        if self.crashed.any():
            xt[:, self.crashed] = self.frozen[:, self.crashed]
