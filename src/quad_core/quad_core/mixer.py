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
        self.any_yaw_last, self.all_yaw_last = bool(self.yaw_last.any()), bool(self.yaw_last.all())
        self._top = self.rotor_max[:, None]

    def rotor_thrusts(self, u: np.ndarray) -> np.ndarray:
        """Rotor thrusts (B, 4) in [0, rotor_max] for wrenches u = [T, tau_x, tau_y, tau_z] (B, 4)."""
        top = self._top
        if not self.any_yaw_last:
            return np.minimum(np.maximum(self._to_rotors(u), 0.0), top)
        f_yaw = (self.alloc_inv[0, :, 3] if self.shared else self.alloc_inv[:, :, 3]) * u[:, 3:4]
        f = self._to_rotors(u) - f_yaw
        # Largest share of the yaw part that keeps each rotor in [0, top] (from the side it moves to).
        room = np.where(f_yaw > 0, top - f, f) / np.maximum(np.abs(f_yaw), 1e-12)
        # The smallest of four columns pairwise: a reduction along a short last axis costs 5x.
        least = np.minimum(np.minimum(room[:, 0], room[:, 1]), np.minimum(room[:, 2], room[:, 3]))
        scale = np.minimum(np.maximum(least, 0.0), 1.0)[:, None]
        if not self.all_yaw_last:
            scale = np.where(self.yaw_last[:, None], scale, 1.0)
        return np.minimum(np.maximum(f + scale * f_yaw, 0.0), top)

    def _to_rotors(self, u: np.ndarray) -> np.ndarray:
        """Unclipped rotor thrusts (B, 4) of wrenches u (B, 4)."""
        if self.shared:
            return u @ self.alloc_inv[0].T
        return np.einsum('bij,bj->bi', self.alloc_inv, u)

    def wrench(self, f: np.ndarray) -> np.ndarray:
        """The wrench (B, 4) rotor thrusts f (B, 4) produce."""
        return f @ self.alloc[0].T if self.shared else np.einsum('bij,bj->bi', self.alloc, f)
