"""Metrics shared by everything that reports: headless runs, graph flights, and (later) bags.

Inputs are plain time series, so the same function scores a lockstep run and what a monitor
received over the topics. Time series may be irregularly sampled (graph arrival times), so
integrals use the trapezoid rule on the actual stamps.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .rotations import wrap_angle

AXES = ('x', 'y', 'z')
ATTITUDE_AXES = ('roll', 'pitch', 'yaw')
INPUTS = ('thrust', 'tau_x', 'tau_y', 'tau_z')


def _integral(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    if len(t) < 2:
        return np.zeros(y.shape[1:])
    dt = np.diff(t)
    return np.sum(0.5 * (y[1:] + y[:-1]) * dt.reshape((-1,) + (1,) * (y.ndim - 1)), axis=0)


SETTLING_BAND_M = 0.05


def tracking_metrics(
    t: np.ndarray,
    position: np.ndarray,
    reference: np.ndarray,
    transient_s: float,
    settling_band_m: float = SETTLING_BAND_M,
) -> dict[str, Any]:
    """Position tracking: RMS and max of the error norm, per axis RMS/max, ISE per axis,
    ``steady_state_xyz_m`` (the mean absolute error per axis for t >= transient_s, time from the
    start of the series) and ``settling_time_xyz_s`` (when each axis error enters and stays in
    +-settling_band_m)."""
    t = np.asarray(t, float)
    err = np.asarray(position, float) - np.asarray(reference, float)
    norm = np.linalg.norm(err, axis=1)
    steady = (t - t[0]) >= transient_s
    if not np.any(steady):
        steady = np.ones_like(norm, dtype=bool)
    return {
        'rms_m': float(np.sqrt(np.mean(norm**2))),
        'max_m': float(np.max(norm)),
        'rms_xyz_m': [float(v) for v in np.sqrt(np.mean(err**2, axis=0))],
        'max_xyz_m': [float(v) for v in np.max(np.abs(err), axis=0)],
        'steady_state_xyz_m': [float(v) for v in np.mean(np.abs(err[steady]), axis=0)],
        'steady_state_window_s': [float(t[steady][0] - t[0]), float(t[-1] - t[0])],
        'ise_xyz': [float(v) for v in _integral(t, err**2)],
        'settling_band_m': settling_band_m,
        'settling_time_xyz_s': settling_time(t, err, settling_band_m),
        'samples': int(len(t)),
    }


def attitude_metrics(t: np.ndarray, euler: np.ndarray, euler_setpoint: np.ndarray) -> dict[str, Any]:
    """Attitude error against the setpoint the attitude loop received: RMS, max and ISE per angle."""
    err = np.asarray(euler, float) - np.asarray(euler_setpoint, float)
    err = wrap_angle(err)
    return {
        'rms_rad': [float(v) for v in np.sqrt(np.mean(err**2, axis=0))],
        'max_rad': [float(v) for v in np.max(np.abs(err), axis=0)],
        'ise_rpy': [float(v) for v in _integral(np.asarray(t, float), err**2)],
    }


def iadu(u: np.ndarray) -> list[float]:
    """IADU_j = sum_k |u_k - u_{k-1}| per input (docs/papers.md §2.6, after Raffo)."""
    u = np.asarray(u, float)
    if len(u) < 2:
        return [0.0] * u.shape[1]
    return [float(v) for v in np.sum(np.abs(np.diff(u, axis=0)), axis=0)]


def settling_time(t: np.ndarray, error: np.ndarray, band: float) -> list[float | None]:
    """Per column: the first time after which |error| stays within band (None if it never does)."""
    t = np.asarray(t, float)
    err = np.abs(np.atleast_2d(np.asarray(error, float).T).T)
    out: list[float | None] = []
    for j in range(err.shape[1]):
        outside = np.nonzero(err[:, j] > band)[0]
        if len(outside) == 0:
            out.append(0.0)
        elif outside[-1] == len(t) - 1:
            out.append(None)
        else:
            out.append(float(t[outside[-1] + 1] - t[0]))
    return out


def transmission_metrics(
    send_times: np.ndarray, heartbeats: int | None = None, events: int | None = None
) -> dict[str, Any]:
    """Counts and inter-event times of the control transmissions.

    send_times: when each message was sent (or arrived). events/heartbeats: the split reported by
    the sender (a receiver cannot tell them apart); None when unknown."""
    s = np.sort(np.asarray(send_times, float))
    gaps = np.diff(s)
    return {
        'sent': int(len(s)),
        'events': None if events is None else int(events),
        'heartbeats': None if heartbeats is None else int(heartbeats),
        'min_inter_event_s': float(np.min(gaps)) if len(gaps) else None,
        'mean_inter_event_s': float(np.mean(gaps)) if len(gaps) else None,
        'max_inter_event_s': float(np.max(gaps)) if len(gaps) else None,
    }


def reduction_pct(periodic_count: int, event_count: int) -> float:
    """How many fewer messages event mode sent, in percent of periodic mode's."""
    if periodic_count <= 0:
        return 0.0
    return 100.0 * (1.0 - event_count / periodic_count)
