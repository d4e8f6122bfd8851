"""Goals and paths as a smooth reference within its limits (docs/planners.md)."""

import numpy as np
import pytest

from quad_position_ctl.core.goals import GoalFollower, GoalLimits

LIMITS = GoalLimits()
DT = 0.02


def _fly(follower, t_max=60.0):
    samples, jerks, t = [], [], 0.0
    while not follower.arrived and t < t_max:
        samples.append(follower.step(t))
        jerks.append(np.linalg.norm(follower.last_jerk))
        t += DT
    return samples, np.array(jerks), t


@pytest.mark.parametrize('seed', range(8))
def test_a_goal_is_reached_within_every_limit_and_without_overshoot(seed):
    rng = np.random.default_rng(seed)
    start, goal = rng.uniform(-3, 3, 3), rng.uniform(-3, 3, 3)
    f = GoalFollower(LIMITS, DT)
    f.start(start, 0.0)
    f.fly_to([(goal, 2.0)])
    samples, jerks, t = _fly(f)
    assert f.arrived and np.allclose(samples[-1].position, goal, atol=1e-3)
    speeds = [np.linalg.norm(s.velocity) for s in samples]
    accels = [np.linalg.norm(s.acceleration) for s in samples]
    assert max(speeds) <= LIMITS.max_speed_m_s + 1e-9
    assert max(accels) <= LIMITS.max_accel_m_s2 + 1e-9
    assert jerks.max() <= LIMITS.max_jerk_m_s3 + 1e-9
    direction = (goal - start) / np.linalg.norm(goal - start)
    past = max(float(np.dot(s.position - goal, direction)) for s in samples)
    assert past < 0.02  # at most 2 cm beyond the goal
    # No slower than twice a bang-bang profile at the speed limit, plus the jerk and braking phases.
    assert t < 2.0 * np.linalg.norm(goal - start) / LIMITS.max_speed_m_s + 4.0
    assert samples[-1].yaw == pytest.approx(2.0, abs=1e-6)


def test_a_path_passes_every_waypoint_and_stops_at_the_last():
    f = GoalFollower(LIMITS, DT)
    f.start(np.zeros(3), 0.0)
    square = [((1.0, 0.0, 1.0), 0.0), ((1.0, 1.0, 1.0), 0.0), ((0.0, 1.0, 1.0), 0.0), ((0.0, 0.0, 1.0), 0.0)]
    f.fly_to(square)
    samples, _, _ = _fly(f)
    assert f.arrived
    for point, _ in square:
        closest = min(np.linalg.norm(s.position - point) for s in samples)
        assert closest < LIMITS.acceptance_m + 0.05, (point, closest)


def test_yaw_turns_at_the_rate_limit_the_short_way():
    f = GoalFollower(LIMITS, DT)
    f.start(np.zeros(3), 3.0)
    f.fly_to([((0.0, 0.0, 0.0), -3.0)])  # 0.28 rad the short way, across +-pi
    s = f.step(0.0)
    assert s.yaw_rate == pytest.approx(LIMITS.max_yaw_rate)


def test_an_empty_path_is_refused():
    f = GoalFollower(LIMITS, DT)
    f.start(np.zeros(3), 0.0)
    with pytest.raises(ValueError, match='at least one waypoint'):
        f.fly_to([])
