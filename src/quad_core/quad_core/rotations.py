"""Rotations in the conventions of the whole project, on arrays with any leading batch shape.

REP 103: world frame ENU (z up), body frame FLU. Quaternions are (x, y, z, w) as on the ROS wire
and rotate body vectors into the world frame. Euler angles are ZYX (yaw, then pitch, then roll),
stored in the order (roll, pitch, yaw) -- papers 001/003's eta; paper 002 orders pitch first and
is mapped inside its controller.
"""

from __future__ import annotations

import numpy as np

from .compiled import COMPILED, kernel


def columns(*cols: np.ndarray) -> np.ndarray:
    """Arrays of one shape S stacked on a new last axis, (*S, len(cols)): np.stack(cols, -1)
    at a third of its cost (hot paths run it 65,000 times per Monte Carlo chunk)."""
    out = np.empty(np.shape(cols[0]) + (len(cols),))
    for i, c in enumerate(cols):
        out[..., i] = c
    return out


def quat_to_rotmat(q: np.ndarray) -> np.ndarray:
    """Rotation matrix (..., 3, 3) of unit quaternions (..., 4) in (x, y, z, w) order."""
    x, y, z, w = np.moveaxis(np.asarray(q, dtype=float), -1, 0)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    r = np.empty(np.shape(x) + (3, 3))
    r[..., 0, 0] = 1 - 2 * (yy + zz)
    r[..., 0, 1] = 2 * (xy - wz)
    r[..., 0, 2] = 2 * (xz + wy)
    r[..., 1, 0] = 2 * (xy + wz)
    r[..., 1, 1] = 1 - 2 * (xx + zz)
    r[..., 1, 2] = 2 * (yz - wx)
    r[..., 2, 0] = 2 * (xz - wy)
    r[..., 2, 1] = 2 * (yz + wx)
    r[..., 2, 2] = 1 - 2 * (xx + yy)
    return r


def rotate_one(q: tuple[float, float, float, float], v: tuple[float, float, float]) -> list[float]:
    """quat_to_rotmat(q) @ v for one quaternion (x, y, z, w) and one vector, in Python floats:
    a per-message conversion, where numpy's cost per call outweighs 9 multiplications."""
    x, y, z, w = q
    vx, vy, vz = v
    xx, yy, zz, xy, xz, yz, wx, wy, wz = x * x, y * y, z * z, x * y, x * z, y * z, w * x, w * y, w * z
    return [
        (1 - 2 * (yy + zz)) * vx + 2 * (xy - wz) * vy + 2 * (xz + wy) * vz,
        2 * (xy + wz) * vx + (1 - 2 * (xx + zz)) * vy + 2 * (yz - wx) * vz,
        2 * (xz - wy) * vx + 2 * (yz + wx) * vy + (1 - 2 * (xx + yy)) * vz,
    ]


def euler_to_quat(euler: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) of ZYX Euler angles (..., 3) = (roll, pitch, yaw)."""
    e = np.asarray(euler, dtype=float)
    hr, hp, hy = e[..., 0] / 2, e[..., 1] / 2, e[..., 2] / 2
    cr, sr, cp, sp, cy, sy = np.cos(hr), np.sin(hr), np.cos(hp), np.sin(hp), np.cos(hy), np.sin(hy)
    return np.stack(
        [
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
            cr * cp * cy + sr * sp * sy,
        ],
        axis=-1,
    )


def rotmat_to_euler(r: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (roll, pitch, yaw) of rotation matrices (..., 3, 3)."""
    roll = np.arctan2(r[..., 2, 1], r[..., 2, 2])
    pitch = -np.arcsin(np.clip(r[..., 2, 0], -1.0, 1.0))
    yaw = np.arctan2(r[..., 1, 0], r[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def euler_to_rotmat(euler: np.ndarray) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) of Euler angles (..., 3)."""
    return quat_to_rotmat(euler_to_quat(euler))


@kernel
def euler_of(x: float, y: float, z: float, w: float) -> tuple:
    """ZYX Euler angles (roll, pitch, yaw) of the unit quaternion (x, y, z, w): the entries of
    quat_to_rotmat that rotmat_to_euler reads, without forming the matrix. On floats (compiled,
    for kernels) or on arrays of one shape, elementwise (its Python source, for quat_to_euler)."""
    yy = y * y
    roll = np.arctan2(2 * (y * z + w * x), 1 - 2 * (x * x + yy))
    pitch = -np.arcsin(np.minimum(np.maximum(2 * (x * z - w * y), -1.0), 1.0))
    yaw = np.arctan2(2 * (x * y + w * z), 1 - 2 * (yy + z * z))
    return roll, pitch, yaw


@kernel(signature='void(f8[:, :], f8[:, :])')
def euler_rows(q: np.ndarray, out: np.ndarray) -> None:
    """euler_of for every row of q (B, 4), into out (B, 3)."""
    for i in range(q.shape[0]):
        out[i, 0], out[i, 1], out[i, 2] = euler_of(q[i, 0], q[i, 1], q[i, 2], q[i, 3])


def quat_to_euler(q: np.ndarray) -> np.ndarray:
    """ZYX Euler angles (roll, pitch, yaw) of unit quaternions (..., 4) in (x, y, z, w) order."""
    q = np.asarray(q, dtype=float)
    if q.ndim == 2 and COMPILED:  # rows: one compiled call instead of some twenty numpy ones
        out = np.empty((len(q), 3))
        euler_rows(q, out)
        return out
    return columns(*euler_of.py_func(q[..., 0], q[..., 1], q[..., 2], q[..., 3]))


def body_rates_to_euler_rates(euler: np.ndarray, omega: np.ndarray, trig: tuple | None = None) -> np.ndarray:
    """eta_dot = W(eta)^-1 omega for ZYX angles; omega is the body (FLU) angular velocity.
    trig: (sin roll, cos roll, sin pitch, cos pitch) of euler when the caller has them."""
    if trig is None:
        if euler.ndim == 2 and COMPILED:  # rows: one compiled call instead of some ten numpy ones
            out = np.empty((len(euler), 3))
            euler_rates_rows(euler, omega, out)
            return out
        roll, pitch = euler[..., 0], euler[..., 1]
        trig = np.sin(roll), np.cos(roll), np.sin(pitch), np.cos(pitch)
    return columns(*euler_rates_of.py_func(*trig, omega[..., 0], omega[..., 1], omega[..., 2]))


@kernel
def euler_rates_of(sr: float, cr: float, sp: float, cp: float, p: float, q: float, r: float) -> tuple:
    """W(eta)^-1 (p, q, r) for ZYX angles given as sin and cos of roll (sr, cr) and pitch (sp, cp);
    on floats (compiled, for kernels) or on arrays of one shape, elementwise."""
    yz = (sr * q + cr * r) / cp
    return p + sp * yz, cr * q - sr * r, yz


@kernel(signature='void(f8[:, :], f8[:, :], f8[:, :])')
def euler_rates_rows(euler: np.ndarray, omega: np.ndarray, out: np.ndarray) -> None:
    """euler_rates_of for every row of euler and omega (B, 3), into out (B, 3)."""
    for i in range(euler.shape[0]):
        sr, cr, sp, cp = np.sin(euler[i, 0]), np.cos(euler[i, 0]), np.sin(euler[i, 1]), np.cos(euler[i, 1])
        out[i, 0], out[i, 1], out[i, 2] = euler_rates_of(sr, cr, sp, cp, omega[i, 0], omega[i, 1], omega[i, 2])


@kernel
def wrapped(a: float) -> float:
    """The angle a wrapped to [-pi, pi); on floats (compiled) or arrays (its Python source)."""
    # a - 2 pi floor(...) rather than %: the same values at a fifth of the cost.
    return a - (2 * np.pi) * np.floor((a + np.pi) / (2 * np.pi))


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi)."""
    return wrapped.py_func(np.asarray(a))
