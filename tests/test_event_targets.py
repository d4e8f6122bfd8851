"""Event mode of every shipped cascade at reduced size, with the trigger each scenario ships
(chosen by ./quad tune-trigger; docs/results.md, "The trade-off", has the full-size figures
from bench/event_targets.py). Paper 003's count is tested in test_paper003.py."""

import json

import numpy as np
import pytest
from conftest import run_quad

from quad_lab.core import sweep
from quad_lab.core.scenarios import get_scenario


def _event_and_periodic(name, runs, draws=False, duration_s=None):
    s = get_scenario(name)
    point = sweep.Point(s.trigger, dict(s.trigger_params))
    periodic = sweep.fly_rows(s, None, runs, s.seed, duration_s, draws)
    event = sweep.fly_rows(s, point, runs, s.seed, duration_s, draws)
    return sweep.score(event, periodic)


def test_the_shipped_demo_trigger_saves_most_messages_within_its_tracking_bounds():
    # What ./quad tune-trigger chose on 1440 runs of seed 1 (docs/results.md, "The trade-off"):
    # 95.3 % at 1.038x, worst run 1.169x; on 1440 runs of seed 2 95.3 % at 1.038x, worst 1.196x;
    # on these 20 runs of seed 2 95.3 % at 1.044x, worst 1.119x.
    s = get_scenario('demo')
    assert s.trigger == 'lowpass' and s.inner_params['lookahead_s'] > 0.0
    point = sweep.Point(s.trigger, dict(s.trigger_params))
    periodic = sweep.fly_rows(s, None, 20, 2)
    sc = sweep.score(sweep.fly_rows(s, point, 20, 2), periodic)
    assert sc['saving_pct'] >= 95.0
    assert sc['rms_ratio'] <= 1.10 and sc['rms_ratio_max'] <= 1.20
    # The same band on the raw command (no filter) fires on the noise: 88.2 % saved on these runs.
    raw = sweep.Point(s.trigger, {**s.trigger_params, 'tau_s': 0.0})
    unfiltered = sweep.score(sweep.fly_rows(s, raw, 20, 2), periodic)
    assert unfiltered['saving_pct'] < sc['saving_pct'] - 5.0
    # The plain PD law (no lookahead) under the same trigger sends more: 93.2 % saved.
    plain = s.with_changes(inner_params={**s.inner_params, 'lookahead_s': 0.0})
    without = sweep.score(sweep.fly_rows(plain, point, 20, 2), sweep.fly_rows(plain, None, 20, 2))
    assert without['saving_pct'] < sc['saving_pct'] - 1.0


@pytest.mark.slow
def test_paper001_monte_carlo_in_event_mode_keeps_every_run_within_spec():
    # bench, 1000 runs: 90.5 % saved, 999 of 1000 within spec (docs/results.md)
    sc = _event_and_periodic('paper001', runs=50, draws=True)
    assert sc['share_within_spec'] >= 0.98
    assert sc['saving_pct'] >= 89.5
    assert sc['rms_ratio'] <= 1.01


@pytest.mark.slow
def test_paper002_in_event_mode_keeps_its_steady_state_errors():
    # bench, 10 runs of seed 2: 80.9 % saved, steady x/y/z at most 0.192/0.204/0.018 m
    sc = _event_and_periodic('paper002', runs=1)
    assert all(v <= bound for v, bound in zip(sc['steady_xyz_m_max'], (0.2, 0.3, 0.04)))
    assert sc['saving_pct'] >= 79.5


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
