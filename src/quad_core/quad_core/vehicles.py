"""Vehicle parameter sets, one per paper (docs/papers.md), with a scale factor per parameter.

Units SI. The plant uses the (possibly scaled) true values; controllers always get the nominal set.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from .params import ParameterError

GRAVITY = 9.81


@dataclass(frozen=True)
class Vehicle:
    """A quadrotor's physical parameters.

    inertia: (Ixx, Iyy, Izz, Ixy) kg m^2 about body FLU axes; drag_linear: N s/m per world axis;
    drag_angular: N m s/rad per body axis; arm: rotor distance from the centre (m); yaw_coeff:
    rotor reaction torque per newton of thrust (m); rotor_max: per-rotor thrust limit (N);
    frame: 'x' or '+'; thrust_gain / torque_gain: actuator effectiveness (1 = as commanded),
    the place where paper 002's gain errors delta_i live (docs/papers.md §3.7).
    actuator: 'rotors' mixes the command into four rotors clipped to [0, rotor_max] (what a real
    airframe does); 'wrench' applies thrust in [0, 4 rotor_max] and the torques as commanded,
    the independent inputs of the model a paper states when its inertia makes rotor limits
    meaningless (paper 003's I = 1.25 kg m^2 at l = 0.2 m would need rotor differentials of
    tens of newtons on a 2 kg vehicle). mixer: 'clip' clips each rotor of the full mix;
    'yaw_last' mixes thrust, roll and pitch first and scales the yaw part down until the rotors
    fit (PX4's mixer desaturates yaw first), so a yaw demand at low thrust does not become lift.
    """

    name: str
    mass: float
    inertia: tuple[float, float, float, float]
    drag_linear: tuple[float, float, float] = (0.0, 0.0, 0.0)
    drag_angular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    arm: float = 0.2
    yaw_coeff: float = 0.016
    rotor_max: float = 10.0
    frame: str = 'x'
    thrust_gain: float = 1.0
    torque_gain: tuple[float, float, float] = (1.0, 1.0, 1.0)
    gravity: float = GRAVITY
    actuator: str = 'rotors'
    mixer: str = 'clip'

    def __post_init__(self) -> None:
        if not self.mass > 0:
            raise ParameterError(f'vehicle {self.name}: mass must be positive, got {self.mass}')
        if min(self.inertia[:3]) <= 0:
            raise ParameterError(f'vehicle {self.name}: principal inertias must be positive')
        if self.frame not in ('x', '+'):
            raise ParameterError(f"vehicle {self.name}: frame must be 'x' or '+', got {self.frame!r}")
        if self.actuator not in ('rotors', 'wrench'):
            raise ParameterError(f"vehicle {self.name}: actuator must be 'rotors' or 'wrench', got {self.actuator!r}")
        if self.mixer not in ('clip', 'yaw_last'):
            raise ParameterError(f"vehicle {self.name}: mixer must be 'clip' or 'yaw_last', got {self.mixer!r}")
        if self.arm <= 0 or self.yaw_coeff <= 0 or self.rotor_max <= 0:
            raise ParameterError(f'vehicle {self.name}: arm, yaw_coeff and rotor_max must be positive')

    @property
    def hover_thrust(self) -> float:
        return self.mass * self.gravity

    @property
    def inertia_matrix(self) -> np.ndarray:
        ixx, iyy, izz, ixy = self.inertia
        return np.array([[ixx, -ixy, 0.0], [-ixy, iyy, 0.0], [0.0, 0.0, izz]])

    def scaled(self, **factors: float) -> Vehicle:
        """A copy with parameters multiplied by factors (mass=1.2, inertia=0.8, ...): uncertainty."""
        changes = {}
        for key, k in factors.items():
            if key not in SCALABLE:
                raise ParameterError(f'cannot scale {key!r} (scalable: {", ".join(SCALABLE)})')
            value = getattr(self, key)
            # A tuple parameter takes one factor for all its entries or one per entry.
            ks = tuple(k) if isinstance(k, (tuple, list, np.ndarray)) else None
            if ks is not None and (not isinstance(value, tuple) or len(ks) not in (len(value), 3)):
                raise ParameterError(f'{key} takes one scale factor, got {len(ks)}')
            if not all(f > 0 for f in (ks or (k,))):
                raise ParameterError(f'scale factor for {key} must be positive, got {k}')
            if isinstance(value, tuple):
                ks = ks or (k,) * len(value)
                changes[key] = tuple(v * f for v, f in zip(value, ks)) + value[len(ks) :]
            else:
                changes[key] = value * k
        return dataclasses.replace(self, **changes) if changes else self

    def allocation(self) -> np.ndarray:
        """A (4x4): [thrust, tau_x, tau_y, tau_z] = A @ rotor thrusts.

        Rotor i at angle a_i in the body plane, spin s_i = +1 (counter-clockwise seen from above,
        reaction torque -z... sign folded into yaw_coeff) alternating around the frame."""
        if self.frame == '+':
            angles = np.radians([0.0, 90.0, 180.0, 270.0])
        else:
            angles = np.radians([45.0, 135.0, 225.0, 315.0])
        px, py = self.arm * np.cos(angles), self.arm * np.sin(angles)
        spin = np.array([1.0, -1.0, 1.0, -1.0])
        return np.vstack([np.ones(4), py, -px, spin * self.yaw_coeff])


SCALABLE = ('mass', 'inertia', 'drag_linear', 'drag_angular', 'thrust_gain', 'torque_gain', 'rotor_max')
# Scaled by one factor or one per axis; with one per axis the inertia's product term I_xy keeps its value.
PER_AXIS_SCALES = ('inertia', 'drag_linear', 'drag_angular', 'torque_gain')

# docs/papers.md §1.1: Quanser Qball-X4 (total thrust 125 N over four rotors).
PAPER000 = Vehicle(
    'paper000', mass=1.4, inertia=(0.03, 0.03, 0.04, 0.0), arm=0.2, yaw_coeff=0.04, rotor_max=31.25, frame='+'
)
# docs/papers.md §2.2, Table 1 of paper 001 (Raffo's vehicle); I_xy as read from the table. Its
# yaw authority is small (0.09 N m): with a plain clipping mixer, yaw demands of the light Monte
# Carlo draws turned into lift; a yaw-last mixer, as PX4 flies, keeps the lift.
PAPER001 = Vehicle(
    'paper001',
    mass=0.74,
    inertia=(4e-3, 4e-3, 8e-3, 4e-4),
    drag_linear=(0.01, 0.01, 0.01),
    drag_angular=(0.01, 0.01, 0.01),
    arm=0.21,
    yaw_coeff=0.0108,
    rotor_max=4.0,
    frame='+',
    mixer='yaw_last',
)
# docs/papers.md §3.7: TAQS-like substitute; drag a_1 = 0.1 1/s -> 0.1 m, angular 0.5 1/s -> 0.5 I.
PAPER002 = Vehicle(
    'paper002',
    mass=1.6,
    inertia=(0.03, 0.03, 0.05, 0.0),
    drag_linear=(0.16, 0.16, 0.16),
    drag_angular=(0.015, 0.015, 0.025),
    arm=0.325,
    yaw_coeff=0.02,
    rotor_max=12.0,
    frame='+',
)
# docs/papers.md §4.1: Zuo/Wang model family (k1..k3 translational, k4..k6 rotational x l).
PAPER003 = Vehicle(
    'paper003',
    mass=2.0,
    inertia=(1.25, 1.25, 2.5, 0.0),
    drag_linear=(0.01, 0.01, 0.01),
    drag_angular=(0.012 * 0.2, 0.012 * 0.2, 0.012),
    arm=0.2,
    yaw_coeff=0.05,
    rotor_max=15.0,
    frame='x',
    gravity=9.8,
    actuator='wrench',
)

VEHICLES = {v.name: v for v in (PAPER000, PAPER001, PAPER002, PAPER003)}


def get_vehicle(name: str) -> Vehicle:
    if name not in VEHICLES:
        raise ParameterError(f'unknown vehicle {name!r} (known: {", ".join(sorted(VEHICLES))})')
    return VEHICLES[name]
