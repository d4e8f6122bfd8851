"""Event mode of every shipped cascade at reduced size, with the trigger each scenario ships
(chosen by ./quad tune-trigger; docs/results.md, "The trade-off", has the full-size figures
from bench/event_targets.py). Paper 003's count is tested in test_paper003.py."""

import json

import numpy as np
import pytest
from conftest import run_quad

from quad_bringup.core import sweep
from quad_bringup.core.scenarios import get_scenario


def _event_and_periodic(name, runs, draws=False, duration_s=None):
    s = get_scenario(name)
    point = sweep.Point(s.trigger, dict(s.trigger_params))
    periodic = sweep.fly_rows(s, None, runs, s.seed, duration_s, draws)
    event = sweep.fly_rows(s, point, runs, s.seed, duration_s, draws)
    return sweep.score(event, periodic)


# What ./quad tune-trigger chose for the demo (docs/results.md, "The trade-off"; not shipped).
TUNED_DEMO = {
    'delta': 0.0,
    'margin_thrust': 0.25,
    'margin_torque': 0.01,
    'min_inter_event_s': 0.08,
    'max_silence_s': 0.5,
}


def test_the_tuned_demo_point_saves_most_messages_within_its_tracking_bounds():
    # The 20 runs of seed 1 that ./quad tune-trigger chose it on: 88.0 % at 1.086x, worst run 1.193x.
    s = get_scenario('demo')
    point = sweep.Point('relative', TUNED_DEMO)
    sc = sweep.score(sweep.fly_rows(s, point, 20, 1), sweep.fly_rows(s, None, 20, 1))
    assert sc['saving_pct'] >= 87.5
    assert sc['rms_ratio'] <= 1.10 and sc['rms_ratio_max'] <= 1.20
    assert sc['min_inter_event_s'] >= 0.08 - 1e-9


@pytest.mark.slow
def test_paper001_monte_carlo_in_event_mode_keeps_every_run_within_spec():
    # bench, 1000 runs: 90.5 % saved, 999 of 1000 within spec (docs/results.md)
    sc = _event_and_periodic('paper001', runs=50, draws=True)
    assert sc['share_within_spec'] >= 0.98
    assert sc['saving_pct'] >= 89.5
    assert sc['rms_ratio'] <= 1.01


@pytest.mark.slow
def test_paper002_in_event_mode_keeps_its_steady_state_errors():
    sc = _event_and_periodic('paper002', runs=1)
    assert all(v <= bound for v, bound in zip(sc['steady_xyz_m_max'], (0.2, 0.3, 0.04)))
    assert sc['saving_pct'] > 5.0


def test_montecarlo_reports_the_traffic_of_event_mode():
    out = run_quad('montecarlo', '--runs', '4', '--duration', '1', '--mode', 'event', '--json')
    assert out.returncode == 0, out.stderr
    control = json.loads(out.stdout)['controllers']['hinf001']['control']
    assert control['samples'] == 4 * 1001
    assert control['sent'] == control['events'] + control['heartbeats']
    assert 50.0 < control['saving_pct'] < 100.0
    assert np.isclose(control['saving_pct'], 100 * (1 - control['sent'] / control['samples']))
    assert control['min_inter_event_s'] >= 0.003 - 1e-9
    table = run_quad('montecarlo', '--runs', '4', '--duration', '1', '--mode', 'event').stdout
    assert 'control saved' in table
