"""Paper 000 (docs/papers.md §1): the fuzzy-tuned RISE on z, roll, pitch and yaw settles
within the 2 % band in under 2 s without input uncertainty and under 3 s with
Delta g = diag(0.8, 0.5, 0.7, 0.6), the paper's Gaussian d(t) on; zero steady-state error.
Reduced to the first 15 s of the 60 s scenario (settling happens in the first 3 s; the steady
state is checked from 10 s), about 8 s per case here."""

import numpy as np
import pytest

from quad_core.rise import RULES_BETA, RULES_K, RiseChannels, fuzzy_gains
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario
from quad_lab.reproduce import settling_000

DURATION_S = 15.0


@pytest.fixture(scope='module')
def runs():
    return {name: simulate(get_scenario(name), duration_s=DURATION_S) for name in ('paper000', 'paper000_dg')}


@pytest.mark.slow  # flies the scenario
@pytest.mark.parametrize('name, bound', [('paper000', 2.0), ('paper000_dg', 3.0)])
def test_every_output_settles_in_time(runs, name, bound):
    settle = settling_000(runs[name])
    assert all(v is not None and v < bound for v in settle), settle


@pytest.mark.slow  # flies the scenario
@pytest.mark.parametrize('name', ['paper000', 'paper000_dg'])
def test_steady_state_error_is_about_zero(runs, name):
    r = runs[name]
    late = r.t >= 10.0
    # Measured after 10 s: at most 1.6e-3 m on z and 1.9e-3 rad on the angles (both cases);
    # 4e-3 leaves 2x for legitimate changes and fails an integrator that stops short.
    assert np.max(np.abs(r.position[late, 0, 2] - r.reference[late, 2])) < 4e-3
    assert np.max(np.abs(r.euler[late, 0] - r.setpoint[late, 0, :3])) < 4e-3


@pytest.mark.slow  # flies the scenario
def test_the_controller_keeps_its_thrust_within_the_qball_limit(runs):
    # The controller's own output (the setpoint), before the plant's rotor clip: its anti-windup
    # limits are 0 and 125 N, and the climb's deceleration drives it to the lower one.
    for r in runs.values():
        thrust = r.setpoint[:, 0, 3]
        assert np.min(thrust) >= 0.0 and np.max(thrust) <= 125.0
        assert np.min(thrust) == 0.0


@pytest.mark.slow  # flies the scenario
def test_delta_g_scales_the_applied_thrust_by_b1(runs):
    # Paper 000's case 2: the rotors deliver b1 = 0.8 of the commanded thrust. After the climb's
    # transient no rotor sits at 0 or 31.25 N (commands of 17.6-19.6 N), so nothing clips there.
    r = runs['paper000_dg']
    commanded, applied = r.setpoint[:, 0, 3], r.command[:, 0, 0]
    after = r.t >= 3.0
    assert np.allclose(applied[after], 0.8 * commanded[after], rtol=1e-12, atol=1e-9)
    # Without the uncertainty the same samples get what was commanded.
    nominal = runs['paper000']
    after = nominal.t >= 3.0
    assert np.allclose(nominal.command[after, 0, 0], nominal.setpoint[after, 0, 3], rtol=1e-12, atol=1e-9)


@pytest.mark.slow  # flies the scenario
def test_uncertainty_case_needs_more_thrust_in_steady_state(runs):
    # b1 = 0.8: the same lift needs 1/0.8 of the command (docs/papers.md §1.5: 14.3 N vs 17.9 N).
    nominal = np.mean(runs['paper000'].setpoint[-1000:, 0, 3])
    uncertain = np.mean(runs['paper000_dg'].setpoint[-1000:, 0, 3])
    assert uncertain / nominal == pytest.approx(1 / 0.8, rel=0.03)


def test_tuner_gives_the_rule_table_at_the_corners():
    levels_k, levels_b = np.array([5.0, 10.0, 20.0]), np.array([0.5, 1.0, 2.0])
    for i, e in enumerate((-1.0, 0.0, 1.0)):
        for j, de in enumerate((-1.0, 0.0, 1.0)):
            k, beta = fuzzy_gains(np.array(e), np.array(de), levels_k, levels_b)
            assert k == levels_k[RULES_K[i, j]] and beta == levels_b[RULES_BETA[i, j]]
    # Between the corners the output is a weighted average: smooth, within the singletons.
    k, beta = fuzzy_gains(np.linspace(-2, 2, 41), np.linspace(2, -2, 41), levels_k, levels_b)
    assert np.all((k >= 5.0) & (k <= 20.0)) and np.all((beta >= 0.5) & (beta <= 2.0))


def test_symmetric_reading_depends_on_magnitudes_only():
    levels = np.array([5.0, 10.0, 20.0])
    a = fuzzy_gains(np.array(0.4), np.array(-0.3), levels, levels, 'symmetric')
    b = fuzzy_gains(np.array(-0.4), np.array(0.3), levels, levels, 'symmetric')
    assert a == b


def test_anti_windup_freezes_the_integral_only_into_saturation():
    rise = RiseChannels([3.0], [5.0], [1.0], [1.0], [[10, 20, 40]], [[0.5, 1, 2]], 0.001)
    rise.reset(np.array([[-1.0]]), np.array([[0.0]]), np.array([[9.81]]))
    rise.update(np.array([[-1.0]]), np.array([[0.0]]))
    assert rise.nu_rate[0, 0] > 0  # below the reference: nu pushes up
    rise.saturated(np.array([[True]]), np.array([[False]]))
    assert rise.nu[0, 0] == 0.0  # at the high limit: frozen
    rise.saturated(np.array([[False]]), np.array([[True]]))
    assert rise.nu[0, 0] > 0.0  # at the low limit it may leave it
