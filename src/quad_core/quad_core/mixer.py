"""The rotor mixer: body wrench -> per-rotor thrusts within the rotors' limits, one
implementation for the plant (what the rotors deliver) and for the attitude node's optional
rotor output (what a simulator that takes rotor commands is sent).

Each rotor is clipped to [0, rotor_max]; for a vehicle with mixer 'yaw_last' (PX4's mixer
desaturates yaw first) thrust, roll and pitch are mixed, the yaw part is scaled down until every
rotor fits, and what still does not fit is clipped. Without the priority a yaw demand at low
collective thrust turns into extra lift when rotors clip at zero (seen in the paper 001 Monte
Carlo: light vehicles could not descend).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .compiled import kernel
from .vehicles import Vehicle


class Mixer:
    """The mixers of a batch of B vehicles (rows)."""

    def __init__(self, vehicles: Sequence[Vehicle]) -> None:
        self.rotor_max = np.array([v.rotor_max for v in vehicles], float)
        self.alloc = np.stack([v.allocation() for v in vehicles])
        self.alloc_inv = np.linalg.inv(self.alloc)
        # A Monte Carlo batch scales masses and inertias, not the frame: one matrix then serves
        # every row (a plain matrix product instead of a batched einsum per command).
        self.shared = bool(np.all(self.alloc == self.alloc[0]))
        self.yaw_last = np.array([v.mixer == 'yaw_last' for v in vehicles])
        self._inv = self.alloc_inv[:1] if self.shared else self.alloc_inv

    def rotor_thrusts(self, u: np.ndarray) -> np.ndarray:
        """Rotor thrusts (B, 4) in [0, rotor_max] for wrenches u = [T, tau_x, tau_y, tau_z] (B, 4)."""
        out = np.empty((len(self.rotor_max), 4))
        mix_rows(np.asarray(u, float), self._inv, self.yaw_last, self.rotor_max, out)
        return out

    def wrench(self, f: np.ndarray) -> np.ndarray:
        """The wrench (B, 4) rotor thrusts f (B, 4) produce."""
        return f @ self.alloc[0].T if self.shared else np.einsum('bij,bj->bi', self.alloc, f)


@kernel(signature='void(f8[:, :], f8[:, :, :], b1[:], f8[:], f8[:, :])')
def mix_rows(
    u: np.ndarray, alloc_inv: np.ndarray, yaw_last: np.ndarray, rotor_max: np.ndarray, out: np.ndarray
) -> None:
    """The mixer of the module docstring, row by row: out (B, 4) = the rotor thrusts of the
    wrenches u (B, 4) through the inverse allocation alloc_inv (one (4, 4) for all rows, or one
    per row), clipped to [0, rotor_max]; for a yaw_last row the yaw part is scaled down first by
    the largest share that keeps every rotor in range (from the side it moves to)."""
    shared = alloc_inv.shape[0] == 1
    f = np.empty(4)
    f_yaw = np.empty(4)
    for b in range(u.shape[0]):
        m = alloc_inv[0] if shared else alloc_inv[b]
        top = rotor_max[b]
        for r in range(4):
            f[r] = m[r, 0] * u[b, 0] + m[r, 1] * u[b, 1] + m[r, 2] * u[b, 2] + m[r, 3] * u[b, 3]
        if yaw_last[b]:
            least = np.inf
            for r in range(4):
                f_yaw[r] = m[r, 3] * u[b, 3]
                f[r] -= f_yaw[r]
                room = (top - f[r] if f_yaw[r] > 0 else f[r]) / max(abs(f_yaw[r]), 1e-12)
                least = min(least, room)
            scale = min(max(least, 0.0), 1.0)
            for r in range(4):
                f[r] += scale * f_yaw[r]
        for r in range(4):
            out[b, r] = min(max(f[r], 0.0), top)
