"""Goals and paths from a planner (or ~/takeoff, ~/land, ~/hold) as a smooth reference with
speed, acceleration and jerk limits (docs/planners.md).

Each sample moves a point (p, v, a) towards the current waypoint:
    v_d = u min(v_max, sqrt(a_max (d - |v| (tau_v + tau_a))))   (u: unit vector to it, d: its
          distance; the braking law of the last waypoint leads by the two loops' lag, so the
          point stops on it without overshoot; earlier waypoints are passed at v_max)
    a_d = clip((v_d - v) / tau_v, a_max),  j = clip((a_d - a) / tau_a, j_max)
    tau_v = 0.15 v_max / a_max,  tau_a = 0.17 a_max / j_max  (at least two periods)
    a += j dt,  v = clip(v + a dt, v_max),  p += v dt
with |.| clipped as a vector norm, so every limit holds in any direction. A waypoint is passed
once within ``acceptance_m``; the last one is held exactly once reached. Yaw turns towards each
waypoint's yaw at most ``max_yaw_rate`` rad/s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.rotations import wrap_angle
from quad_core.state import RefSample

SETTLE_M = 1e-3  # closer than this to the last waypoint, and slower than SETTLE_M per s: arrived


@dataclass
class GoalLimits:
    max_speed_m_s: float = param(1.0, 'speed limit of goal and path trajectories (m/s)', 0.01, 50.0)
    max_accel_m_s2: float = param(1.5, 'acceleration limit of goal and path trajectories (m/s^2)', 0.01, 50.0)
    max_jerk_m_s3: float = param(5.0, 'jerk limit of goal and path trajectories (m/s^3)', 0.01, 1000.0)
    max_yaw_rate: float = param(1.0, 'yaw rate limit towards a goal yaw (rad/s)', 0.01, 20.0)
    acceptance_m: float = param(0.15, 'a path waypoint counts as passed within this distance (m)', 0.001, 10.0)
    takeoff_height_m: float = param(1.0, '~/takeoff climbs to this height above the ground (m)', 0.1, 100.0)


def _clip_norm(x: np.ndarray, limit: float) -> np.ndarray:
    n = float(np.linalg.norm(x))
    return x * (limit / n) if n > limit else x


class GoalFollower:
    """A jerk-limited point that flies a list of waypoints, sampled once per control period."""

    def __init__(self, limits: GoalLimits, period: float) -> None:
        self.p = limits
        self.period = period
        self.position = np.zeros(3)
        self.velocity = np.zeros(3)
        self.accel = np.zeros(3)
        self.yaw = 0.0
        self.waypoints: list[tuple[np.ndarray, float]] = []

    def start(self, position: np.ndarray, yaw: float, velocity: np.ndarray | None = None) -> None:
        """Begin at the vehicle's state, holding it."""
        self.position = np.array(position, float)
        self.velocity = np.zeros(3) if velocity is None else np.array(velocity, float)
        self.accel = np.zeros(3)
        self.yaw = float(yaw)
        self.waypoints = [(self.position.copy(), self.yaw)]

    def fly_to(self, waypoints: Sequence[tuple[Sequence[float], float]]) -> None:
        """Replace what is being flown by these (position, yaw) waypoints, from where it is now."""
        if not waypoints:
            raise ValueError('a path needs at least one waypoint')
        self.waypoints = [(np.array(p, float), float(yaw)) for p, yaw in waypoints]

    @property
    def arrived(self) -> bool:
        """At the last waypoint and at rest."""
        target, _ = self.waypoints[-1]
        return len(self.waypoints) == 1 and float(np.linalg.norm(target - self.position)) < SETTLE_M

    def step(self, t: float) -> RefSample:
        """Advance one period; the reference sample at t."""
        lim, dt = self.p, self.period
        while len(self.waypoints) > 1 and np.linalg.norm(self.waypoints[0][0] - self.position) < lim.acceptance_m:
            self.waypoints.pop(0)
        target, yaw_goal = self.waypoints[0]
        last = len(self.waypoints) == 1
        gap = target - self.position
        dist = float(np.linalg.norm(gap))
        jerk = np.zeros(3)
        if last and dist < SETTLE_M and np.linalg.norm(self.velocity) < SETTLE_M:
            self.position, self.velocity, self.accel = target.copy(), np.zeros(3), np.zeros(3)
        else:
            tau_v = max(0.15 * lim.max_speed_m_s / lim.max_accel_m_s2, 2 * dt)
            tau_a = max(0.17 * lim.max_accel_m_s2 / lim.max_jerk_m_s3, 2 * dt)
            speed = lim.max_speed_m_s
            if last:
                lead = dist - float(np.linalg.norm(self.velocity)) * (tau_v + tau_a)
                speed = min(speed, np.sqrt(lim.max_accel_m_s2 * max(lead, 0.0)))
            v_goal = gap / dist * speed if dist > 0 else np.zeros(3)
            a_goal = _clip_norm((v_goal - self.velocity) / tau_v, lim.max_accel_m_s2)
            jerk = _clip_norm((a_goal - self.accel) / tau_a, lim.max_jerk_m_s3)
            self.accel = self.accel + jerk * dt
            self.velocity = _clip_norm(self.velocity + self.accel * dt, lim.max_speed_m_s)
            self.position = self.position + self.velocity * dt
        turn = float(np.clip(wrap_angle(yaw_goal - self.yaw), -lim.max_yaw_rate * dt, lim.max_yaw_rate * dt))
        self.yaw = float(wrap_angle(self.yaw + turn))
        self.last_jerk = jerk
        return RefSample(t, self.position.copy(), self.velocity.copy(), self.accel.copy(), self.yaw, turn / dt)
