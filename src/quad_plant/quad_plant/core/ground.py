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

from quad_core.compiled import kernel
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
        impact = np.empty((xt.shape[1], 2))
        before = self.crashed.copy()
        if resolve_contact(xt, self.crashed, self.p.crash_speed, self.p.crash_tilt, impact):
            for row in np.flatnonzero(self.crashed & ~before):
                self.crashes[int(row)] = Crash(t, float(impact[row, 0]), float(impact[row, 1]))
                self.frozen[:, row] = xt[:, row]

    def hold_crashed(self, xt: np.ndarray) -> None:
        """Crashed rows keep the state they crashed in."""
        if self.crashes:
            hold_columns(xt, self.crashed, self.frozen)


@kernel(signature='b1(f8[:, :], b1[:], f8, f8, f8[:, :])')
def resolve_contact(
    xt: np.ndarray, crashed: np.ndarray, crash_speed: float, crash_tilt: float, impact: np.ndarray
) -> bool:
    """The contact of the module docstring for every column of xt (13, B) below the plane and not
    crashed, in place. A column that crashed now is marked in crashed, with its touchdown speed
    and tilt in impact[b] (NaN for the others). Returns whether any crashed now."""
    any_crash = False
    for b in range(xt.shape[1]):
        impact[b, 0] = np.nan
        impact[b, 1] = np.nan
        if not xt[2, b] < 0.0 or crashed[b]:
            continue
        qx, qy, qz, qw = xt[6, b], xt[7, b], xt[8, b], xt[9, b]
        tilt = np.arccos(min(max(1.0 - 2.0 * (qx * qx + qy * qy), -1.0), 1.0))
        speed = -xt[5, b]
        xt[2, b] = 0.0
        for i in (3, 4, 5, 10, 11, 12):
            xt[i, b] = 0.0
        if speed > crash_speed or tilt > crash_tilt:
            impact[b, 0], impact[b, 1] = speed, tilt
            crashed[b] = True
            any_crash = True
        else:
            # Level on the ground, heading kept: the yaw-only quaternion of the current attitude.
            yaw = np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
            xt[6, b], xt[7, b] = 0.0, 0.0
            xt[8, b], xt[9, b] = np.sin(0.5 * yaw), np.cos(0.5 * yaw)
    return any_crash


@kernel(signature='void(f8[:, :], b1[:], f8[:, :])')
def hold_columns(xt: np.ndarray, crashed: np.ndarray, frozen: np.ndarray) -> None:
    """The crashed columns of xt (13, B) back to their frozen state."""
    for b in range(xt.shape[1]):
        if crashed[b]:
            for i in range(13):
                xt[i, b] = frozen[i, b]
