"""Goals and paths from a planner (or ~/takeoff, ~/land, ~/hold) as a smooth reference with
speed, acceleration and jerk limits (docs/planners.md, "The trajectory to a waypoint").

Each sample moves a point (p, v, a) towards the current waypoint, at distance d along the unit
vector u (along it the speed w = v.u and the acceleration c = a.u):
    cruise:  a_d = clip((u s - v) / tau_v, a_max),  j = clip((a_d - a) / tau_a, j_max), with
             s = v_max, or towards the last waypoint the least of v_max, the speed a
             jerk-limited stop within d starts from (stopping_speed) and d / (3 (tau_v + tau_a))
             (linear in the last centimetres, so the point settles instead of circling)
    braking: towards the last waypoint, when the state one period on could no longer stop
             within the distance left, the part of j along u is replaced by the jerk in
             [-j_max, j.u] whose next state stops exactly there (bisection), the sum clipped to
             j_max; so the point brakes on the quickest jerk-limited stop (stopping_distance) and
             comes to rest on the waypoint without passing it
    tau_v = 0.15 v_max / a_max,  tau_a = 0.17 a_max / j_max  (at least two periods)
    a += j dt,  v = clip(v + a dt, v_max),  p += v dt
with the norms clipped as vectors, so every limit holds in any direction. A waypoint is passed
once within ``acceptance_m``; the last one is held exactly once within SETTLE_M of it and slower
than SETTLE_M per second. Yaw turns towards each waypoint's yaw at most ``max_yaw_rate`` rad/s.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from quad_core.params import param
from quad_core.rotations import wrap_angle
from quad_core.state import RefSample

SETTLE_LAG = 3.0  # the linear law's time constant in the loops' lags (docs/planners.md: measured)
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
        """At the last waypoint and at rest there (position and speed within SETTLE_M)."""
        target, _ = self.waypoints[-1]
        near = float(np.linalg.norm(target - self.position)) < SETTLE_M
        return len(self.waypoints) == 1 and near and float(np.linalg.norm(self.velocity)) < SETTLE_M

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
            jerk = self._jerk(gap / dist if dist > 0 else np.zeros(3), dist, last)
            self.accel = _clip_norm(self.accel + jerk * dt, lim.max_accel_m_s2)
            self.velocity = _clip_norm(self.velocity + self.accel * dt, lim.max_speed_m_s)
            self.position = self.position + self.velocity * dt
        turn = float(np.clip(wrap_angle(yaw_goal - self.yaw), -lim.max_yaw_rate * dt, lim.max_yaw_rate * dt))
        self.yaw = float(wrap_angle(self.yaw + turn))
        self.last_jerk = jerk
        return RefSample(t, self.position.copy(), self.velocity.copy(), self.accel.copy(), self.yaw, turn / dt)

    def _jerk(self, u: np.ndarray, dist: float, last: bool) -> np.ndarray:
        """The jerk of the module docstring: the cruise; towards the last waypoint its part along
        u replaced by the braking jerk when the point must brake (the sum within j_max)."""
        lim, dt = self.p, self.period
        tau_v = max(0.15 * lim.max_speed_m_s / lim.max_accel_m_s2, 2 * dt)
        tau_a = max(0.17 * lim.max_accel_m_s2 / lim.max_jerk_m_s3, 2 * dt)
        speed = lim.max_speed_m_s
        if last:  # aim at a speed it can stop from, so near the goal the cruise damps all motion
            linear = dist / (SETTLE_LAG * (tau_v + tau_a))  # a linear law near it: no limit cycle
            speed = min(speed, stopping_speed(dist, lim.max_accel_m_s2, lim.max_jerk_m_s3), linear)
        a_goal = _clip_norm((u * speed - self.velocity) / tau_v, lim.max_accel_m_s2)
        cruise = _clip_norm((a_goal - self.accel) / tau_a, lim.max_jerk_m_s3)
        if not last:
            return cruise
        j_up = float(cruise @ u)
        j_along = self._braking_jerk(dist, float(self.velocity @ u), float(self.accel @ u), j_up)
        if j_along == j_up:
            return cruise
        return _clip_norm(cruise + (j_along - j_up) * u, lim.max_jerk_m_s3)

    def _braking_jerk(self, dist: float, w: float, c: float, j_up: float) -> float:
        """j_up if the state one period on can still stop within the distance then left; else
        the jerk in [-j_max, j_up] after which it stops exactly there (-j_max if none does)."""
        lim, dt = self.p, self.period

        def overshoot(j: float) -> float:
            c1 = float(np.clip(c + j * dt, -lim.max_accel_m_s2, lim.max_accel_m_s2))
            w1 = min(w + c1 * dt, lim.max_speed_m_s)
            return stopping_distance(w1, c1, lim.max_accel_m_s2, lim.max_jerk_m_s3) - (dist - w1 * dt)

        if overshoot(j_up) <= 0.0:
            return j_up
        low, high = -lim.max_jerk_m_s3, j_up
        if overshoot(low) >= 0.0:
            return low
        for _ in range(40):  # the overshoot grows with the jerk: bisect to within 1e-12 of j_max
            mid = 0.5 * (low + high)
            low, high = (mid, high) if overshoot(mid) < 0.0 else (low, mid)
        return low


def stopping_distance(speed: float, accel: float, a_max: float, j_max: float) -> float:
    """Distance (m) the quickest jerk-limited stop covers from speed (m/s) and accel (m/s^2)
    along the way, ending at rest with no acceleration (docs/planners.md): the acceleration
    ramps at j_max to -a_peak, holds, and ramps back to zero. -inf when releasing the
    acceleration at once already stops it (no braking needed)."""
    released = speed + accel * abs(accel) / (2.0 * j_max)
    if released <= 0.0:
        return -np.inf
    peak = np.sqrt(j_max * speed + 0.5 * accel**2)
    hold = 0.0
    if peak > a_max:
        peak = a_max
        hold = (speed + accel**2 / (2.0 * j_max) - a_max**2 / j_max) / a_max
    t1, t3 = (accel + peak) / j_max, peak / j_max
    d1 = speed * t1 + accel * t1**2 / 2.0 - j_max * t1**3 / 6.0
    w1 = speed + accel * t1 - j_max * t1**2 / 2.0
    d2 = w1 * hold - peak * hold**2 / 2.0
    w2 = w1 - peak * hold
    d3 = w2 * t3 - peak * t3**2 / 2.0 + j_max * t3**3 / 6.0
    return d1 + d2 + d3


def stopping_speed(dist: float, a_max: float, j_max: float) -> float:
    """The speed (m/s) whose quickest jerk-limited stop from no acceleration covers dist (m):
    the inverse of stopping_distance(speed, 0, ...)."""
    if dist <= a_max**3 / j_max**2:  # the acceleration never reaches a_max: d = v^1.5 / sqrt(j)
        return float((dist * np.sqrt(j_max)) ** (2.0 / 3.0))
    ramp = a_max / (2.0 * j_max)  # else d = v^2 / (2 a) + v a / (2 j)
    return float(a_max * (-ramp + np.sqrt(ramp**2 + 2.0 * dist / a_max)))
