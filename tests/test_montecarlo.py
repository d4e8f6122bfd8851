"""The Monte Carlo of paper 001 (docs/papers.md §2.6): draws, the vectorised chunks, the
streaming metrics, and the comparison. The 1000-run figures and the time bound are measured by
``bench/montecarlo.py`` and ``./quad reproduce 001`` (docs/results.md); here 4 runs of the full 65 s
mission per cascade (about 1 min), and shortened runs for the mechanics."""

import json

import numpy as np
import pytest
from conftest import run_quad

from quad_core import metrics
from quad_core.vehicles import get_vehicle
from quad_lab import mc_runner
from quad_lab.core import montecarlo as mc
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario


def test_draws_are_uniform_within_50_percent_and_reproducible():
    d = mc.draw(2000, 7)
    for f in (d.mass, d.inertia, d.drag_linear, d.drag_angular):
        assert 0.5 <= f.min() < 0.52 and 1.48 < f.max() <= 1.5
    assert np.abs(d.step_force).min() >= 0.1 and np.abs(d.step_force).max() <= 0.5
    assert d.step_force_time.min() >= 5.0 and d.step_torque_time.max() <= 50.0
    assert np.array_equal(mc.draw(2000, 7).mass, d.mass) and not np.array_equal(mc.draw(2000, 8).mass, d.mass)


def test_streaming_metrics_equal_the_full_log_of_the_same_run():
    s = get_scenario('paper001')
    d = mc.draw(1, 3)
    arrays = mc.run_chunk(s, 'hinf001', 'hinf001', d, 3, 0, duration_s=4.0)
    v = get_vehicle('paper001').scaled(
        mass=float(d.mass[0]),
        inertia=tuple(d.inertia[0]),
        drag_linear=tuple(d.drag_linear[0]),
        drag_angular=tuple(d.drag_angular[0]),
    )
    overrides = {k: getattr(d, k) for k in ('step_force', 'step_force_time', 'step_torque', 'step_torque_time')}
    r = simulate(s, seed=mc.run_seed(3, 0), duration_s=4.0, vehicles=[v], disturbance_overrides=overrides)
    report = r.report()
    full_ise = report['tracking']['ise_xyz'] + report['attitude']['ise_rpy']
    # Same run: the sink's rectangle rule against the trapezoid of the full log, IADU exactly.
    assert arrays['ise'][0] == pytest.approx(full_ise, rel=5e-3)
    assert arrays['iadu'][0] == pytest.approx(metrics.iadu(r.command[:, 0]), rel=1e-9)


def test_results_do_not_depend_on_how_chunks_are_spread(monkeypatch):
    s = get_scenario('paper001')
    monkeypatch.setattr(mc, 'CHUNK_RUNS', 3)
    one = mc_runner.run(s, mc.parse_controllers('hinf001', s), 6, 5, duration_s=1.0, workers=1, progress=False)
    two = mc_runner.run(s, mc.parse_controllers('hinf001', s), 6, 5, duration_s=1.0, workers=2, progress=False)
    for key in ('ise', 'iadu'):
        assert np.array_equal(one['_per_run']['hinf001'][key], two['_per_run']['hinf001'][key])
    assert one['controllers']['hinf001']['share_within_spec'] is None  # 1 s ends before the steady window


@pytest.fixture(scope='module')
def comparison():
    s = get_scenario('paper001')
    return mc_runner.run(s, mc.parse_controllers('hinf001,rct002,pd', s), 4, 1, progress=False)


@pytest.mark.slow
def test_cascade_hinf_meets_the_steady_state_spec_on_the_full_mission(comparison):
    c = comparison['controllers']['hinf001']
    assert comparison['share_within_spec'] == c['share_within_spec'] == 1.0
    assert c['steady_state']['position_max_m']['p95'] < 0.05


@pytest.mark.slow
def test_cascade_hinf_has_lower_mean_ise_than_the_002_and_pd_cascades_on_the_same_draws(comparison):
    c = comparison['controllers']
    for states in (mc.STATES[:3], mc.STATES[3:]):
        ise = {name: sum(c[name]['ise'][st]['mean'] for st in states) for name in c}
        assert ise['hinf001'] < ise['rct002'] and ise['hinf001'] < ise['pd'], ise


def test_cli_json_and_bad_arguments(tmp_path):
    out = run_quad(
        'montecarlo',
        '--scenario',
        '001',
        '--runs',
        '3',
        '--duration',
        '0.5',
        '--json',
        '--plot',
        str(tmp_path / 'box.png'),
    )
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result['runs'] == 3 and set(result['controllers']) == {'hinf001'}
    assert set(result['controllers']['hinf001']['ise']['x']) == {'mean', 'std', 'p5', 'p25', 'p50', 'p75', 'p95'}
    assert (tmp_path / 'box.png').stat().st_size > 10000
    for args in (['--runs', '0'], ['--controllers', 'nope'], ['--duration', '-1']):
        bad = run_quad('montecarlo', *args)
        # argparse's usage lines, then one line naming the culprit (and nothing ran).
        assert bad.returncode == 2 and args[1] in bad.stderr.strip().splitlines()[-1], bad.stderr
        assert bad.stdout == '' and 'Traceback' not in bad.stderr


def test_other_controllers_fly_with_their_defaults_not_the_scenarios_parameters():
    # The demo's PD has a lookahead the RCT does not know; each law keeps its own parameters.
    assert get_scenario('demo').inner_params
    out = run_quad(
        'montecarlo', '--scenario', 'demo', '--runs', '2', '--duration', '0.3', '--controllers', 'pd,rct002', '--json'
    )
    assert out.returncode == 0, out.stderr
    assert set(json.loads(out.stdout)['controllers']) == {'pd', 'rct002'}
