"""Goals and paths as a smooth reference within its limits (docs/planners.md)."""

import numpy as np
import pytest

from quad_position_ctl.core.goals import SETTLE_M, GoalFollower, GoalLimits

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


def _hop(length: float, direction, limits: GoalLimits = LIMITS, dt: float = DT, start=(0.3, -0.2, 1.0)):
    """A goal length (m) away along direction from rest: the follower, its samples, the jerks and
    the time it took to arrive, and the goal."""
    direction = np.asarray(direction, float) / np.linalg.norm(direction)
    start = np.array(start, float)
    goal = start + length * direction
    f = GoalFollower(limits, dt)
    f.start(start, 0.0)
    f.fly_to([(goal, 0.0)])
    samples, jerks, t_max = [], [], 10.0 + 3.0 * length / limits.max_speed_m_s
    t = 0.0
    while not f.arrived and t < t_max:
        samples.append(f.step(t))
        jerks.append(np.linalg.norm(f.last_jerk))
        t += dt
    return f, samples, np.array(jerks), t, goal


LIMIT_SETS = {
    'default': GoalLimits(),
    'brisk': GoalLimits(max_speed_m_s=5.0, max_accel_m_s2=6.0, max_jerk_m_s3=40.0),
    'gentle': GoalLimits(max_speed_m_s=0.3, max_accel_m_s2=0.5, max_jerk_m_s3=1.0),
}


HOPS = [(length, limits, DT) for length in (0.01, 0.05, 0.2, 0.5, 1.0, 1.5, 2.0, 7.0, 50.0) for limits in LIMIT_SETS]
HOPS += [(length, 'default', dt) for length in (0.01, 0.2, 2.0) for dt in (0.001, 0.01)]  # other loop rates


@pytest.mark.parametrize(('length', 'limits', 'dt'), HOPS)
def test_a_hop_of_any_length_arrives_at_rest_without_overshoot_within_every_limit(length, limits, dt):
    lim = LIMIT_SETS[limits]
    f, samples, jerks, t, goal = _hop(length, (1.0, -2.0, 0.5), lim, dt)
    assert f.arrived, (t, samples[-1])
    direction = (goal - samples[0].position) / np.linalg.norm(goal - samples[0].position)
    past = max(float(np.dot(s.position - goal, direction)) for s in samples)
    assert past < 1e-3, past  # never beyond the goal by more than the settling tolerance
    assert max(np.linalg.norm(s.velocity) for s in samples) <= lim.max_speed_m_s + 1e-9
    assert max(np.linalg.norm(s.acceleration) for s in samples) <= lim.max_accel_m_s2 + 1e-9
    assert jerks.max() <= lim.max_jerk_m_s3 + 1e-9
    # At most three times the quickest rest-to-rest profile within the limits, plus a second.
    assert t < 3.0 * quickest_hop_s(length, lim) + 1.0, (t, quickest_hop_s(length, lim))
    # At rest there: it stays, exactly.
    held = [f.step(t + k * dt) for k in range(50)]
    assert all(np.array_equal(s.position, goal) and not s.velocity.any() for s in held)


def quickest_hop_s(length: float, lim: GoalLimits) -> float:
    """The time of the quickest rest-to-rest straight hop within the speed, acceleration and jerk
    limits (the symmetric seven-phase profile; a reference written here, not the follower's)."""
    v, a, j = lim.max_speed_m_s, lim.max_accel_m_s2, lim.max_jerk_m_s3
    for peak_v in np.linspace(v, 0.0, 4001)[:-1]:
        # Reach peak_v from rest: the acceleration ramps to min(a, sqrt(peak_v j)) and back.
        peak_a = min(a, np.sqrt(peak_v * j))
        ramp = peak_a / j
        reach_t = 2 * ramp + (peak_v - peak_a * ramp) / peak_a
        reach_d = peak_v * reach_t / 2.0  # symmetric in velocity: the mean speed is peak_v / 2
        if 2 * reach_d <= length:
            return 2 * reach_t + (length - 2 * reach_d) / peak_v
    return 0.0


def test_arrived_needs_the_speed_at_rest_not_only_the_position():
    f = GoalFollower(LIMITS, DT)
    f.start(np.array([1.0, 2.0, 1.0]), 0.0, velocity=np.array([0.45, 0.0, 0.0]))  # passing the goal
    assert not f.arrived
    f.start(np.array([1.0, 2.0, 1.0]), 0.0)
    assert f.arrived


@pytest.mark.parametrize('height', [0.3, 1.0, 2.5])
def test_a_takeoff_and_a_landing_climb_and_sink_monotonically_and_come_to_rest(height):
    f = GoalFollower(LIMITS, DT)
    f.start(np.array([0.0, 0.0, 0.0]), 0.0)
    for target in (height, 0.0):
        f.fly_to([((0.0, 0.0, target), 0.0)])
        samples, _, _ = _fly(f)
        z = np.array([s.position[2] for s in samples])
        steps = np.diff(z) * np.sign(target - z[0])
        # Towards the height all the way (a step back of at most the settling tolerance), and there.
        assert f.arrived and abs(z[-1] - target) < SETTLE_M and np.all(steps > -SETTLE_M), steps.min()
        for _ in range(round(30.0 / DT)):  # and holds it: no cycling about the height
            assert f.step(0.0).position[2] == target


def test_a_goal_behind_a_moving_point_is_reached_and_held():
    f = GoalFollower(LIMITS, DT)
    f.start(np.zeros(3), 0.0, velocity=np.array([LIMITS.max_speed_m_s, 0.0, 0.0]))
    f.fly_to([((-0.5, 0.3, 0.0), 0.0)])
    samples, _, t = _fly(f)
    assert f.arrived and np.allclose(samples[-1].position, (-0.5, 0.3, 0.0), atol=SETTLE_M) and t < 10.0
    assert np.array_equal(f.step(t).position, (-0.5, 0.3, 0.0))  # then held exactly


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
