"""Paper 002 headless (docs/papers.md §3.6-3.7): the robust cascade tracks the
paper-002 reference under the gain errors, 0.5 N steps and sensor noise of the scenario with
steady-state errors within the paper's 0.2 m, 0.3 m and 0.04 m, and beats nominal-only.
Full 200 s scenario (about 12 s per run here)."""

import numpy as np
import pytest

from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario

PAPER_STEADY_STATE_M = (0.2, 0.3, 0.04)


@pytest.fixture(scope='module')
def runs():
    s = get_scenario('paper002')
    robust = simulate(s, 'periodic').report()
    nominal = simulate(s.with_changes(outer='rct002_nominal', inner='rct002_nominal'), 'periodic').report()
    return robust, nominal


def test_the_loops_run_at_the_papers_rates_and_the_step_arrives_at_60_s():
    # Paper 002 section 5: position 33 Hz, attitude 100 Hz; a 0.5 N step in x and y (section 3.7).
    # Measured on a flight, not read back from the scenario: distinct setpoints per second, samples
    # per second, and the x error the step pushes in within 2 s of its onset.
    s = get_scenario('paper002')
    r = simulate(s.with_changes(noise={}), 'periodic', duration_s=64.0)
    sp = r.setpoint[:, 0, :]
    updates = 1 + int(np.sum(np.any(np.diff(sp, axis=0) != 0, axis=1)))
    assert updates / 64.0 == pytest.approx(100 / 3, rel=0.02)
    assert (len(r.t) - 1) / 64.0 == pytest.approx(100.0, rel=1e-3)
    err = r.position[:, 0, 0] - r.reference[:, 0]
    before = np.abs(err[(r.t > 58.0) & (r.t < 60.0)]).max()
    after = np.abs(err[(r.t > 60.0) & (r.t < 62.0)]).max()
    assert after > before + 0.05, (before, after)


@pytest.mark.slow  # flies the scenario
def test_robust_cascade_meets_the_papers_steady_state_errors(runs):
    robust, _ = runs
    ss = robust['tracking']['steady_state_xyz_m']
    assert all(e <= bound for e, bound in zip(ss, PAPER_STEADY_STATE_M)), ss


@pytest.mark.slow  # flies the scenario
def test_robust_beats_nominal_only(runs):
    robust, nominal = runs
    r, n = np.array(robust['tracking']['steady_state_xyz_m']), np.array(nominal['tracking']['steady_state_xyz_m'])
    assert np.all(r < n), (r, n)
    assert robust['tracking']['rms_m'] < 0.5 * nominal['tracking']['rms_m']
