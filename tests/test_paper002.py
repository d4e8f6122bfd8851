"""Paper 002 headless (docs/papers.md §3.6-3.7): the robust cascade tracks the
paper-002 reference under the gain errors, 0.5 N steps and sensor noise of the scenario with
steady-state errors within the paper's 0.2 m, 0.3 m and 0.04 m, and beats nominal-only.
Full 200 s scenario (about 12 s per run here)."""

import numpy as np
import pytest

from quad_bringup.core.lockstep import simulate
from quad_bringup.core.scenarios import get_scenario

pytestmark = pytest.mark.slow

PAPER_STEADY_STATE_M = (0.2, 0.3, 0.04)


@pytest.fixture(scope='module')
def runs():
    s = get_scenario('paper002')
    robust = simulate(s, 'periodic').report()
    nominal = simulate(s.with_changes(outer='rct002_nominal', inner='rct002_nominal'), 'periodic').report()
    return robust, nominal


def test_scenario_is_the_papers(runs):
    s = get_scenario('paper002')
    assert s.outer_rate_hz == pytest.approx(33.33, abs=0.01) and s.inner_rate_hz == 100.0
    assert s.duration_s == 200.0
    assert s.disturbance['step_force'][:2] == (0.5, 0.5)


def test_robust_cascade_meets_the_papers_steady_state_errors(runs):
    robust, _ = runs
    ss = robust['tracking']['steady_state_xyz_m']
    assert all(e <= bound for e, bound in zip(ss, PAPER_STEADY_STATE_M)), ss


def test_robust_beats_nominal_only(runs):
    robust, nominal = runs
    r, n = np.array(robust['tracking']['steady_state_xyz_m']), np.array(nominal['tracking']['steady_state_xyz_m'])
    assert np.all(r < n), (r, n)
    assert robust['tracking']['rms_m'] < 0.5 * nominal['tracking']['rms_m']
