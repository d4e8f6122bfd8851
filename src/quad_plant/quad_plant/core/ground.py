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
        rows = np.flatnonzero((xt[2] < 0.0) & ~self.crashed)
        if not len(rows):
            return
        # Only the rows below the plane: during a take-off of a large batch most rows are not.
        x = xt[:, rows]
        qx, qy, qz, qw = x[6:10]
        tilt = np.arccos(np.clip(1.0 - 2.0 * (qx * qx + qy * qy), -1.0, 1.0))
        speed = -x[5]
        crash = (speed > self.p.crash_speed) | (tilt > self.p.crash_tilt)
        for i in np.flatnonzero(crash):
            self.crashes[int(rows[i])] = Crash(t, float(speed[i]), float(tilt[i]))
        x[2] = 0.0
        x[3:6] = 0.0
        x[10:13] = 0.0
        rest = ~crash
        # Level on the ground, heading kept: the yaw-only quaternion of the current attitude.
        yaw = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        x[6, rest], x[7, rest] = 0.0, 0.0
        x[8, rest], x[9, rest] = np.sin(0.5 * yaw[rest]), np.cos(0.5 * yaw[rest])
        xt[:, rows] = x
        self.crashed[rows[crash]] = True
        self.frozen[:, rows[crash]] = x[:, crash]

    def hold_crashed(self, xt: np.ndarray) -> None:
        """Crashed rows keep the state they crashed in."""
        if self.crashed.any():
            xt[:, self.crashed] = self.frozen[:, self.crashed]
