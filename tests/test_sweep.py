"""./quad sweep and ./quad tune-trigger (docs/triggers.md, "Sweeping and tuning"): the grid, the
score against the periodic rows, the Pareto front, the choice under bounds, and a parameter
file the attitude node takes as it is."""

import json
import re
import signal
import subprocess
import threading

import numpy as np
import pytest
import yaml
from conftest import run_quad

from quad_core.params import ParameterError
from quad_lab.core import sweep
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario
from quad_lab.node_params import tuned_parameter_file
from quad_runner.graph import domain_lease, executable, graph_env

DEMO = get_scenario('demo')


def test_axis_takes_lists_and_spaced_ranges():
    assert sweep.parse_axis('relative.margin_torque=0.01,0.02').values == (0.01, 0.02)
    geometric = sweep.parse_axis('state_error.sigma0=1e-5:1e-3:3').values
    np.testing.assert_allclose(geometric, [1e-5, 1e-4, 1e-3])
    assert sweep.parse_axis('relative.delta=0:0.1:3').values == (0.0, 0.05, 0.1)


@pytest.mark.parametrize(
    'text,message',
    [
        ('relative.margin_torque', 'expected TRIGGER.PARAM'),
        ('relative.bogus=1', "no parameter 'bogus'"),
        ('nosuch.sigma0=1', 'nosuch'),
        ('relative.delta=a,b', 'must be numbers'),
        ('relative.delta=1,nan', 'finite'),
    ],
)
def test_a_bad_axis_is_refused_with_its_reason(text, message):
    with pytest.raises(ParameterError, match=message):
        sweep.parse_axis(text)


def test_grid_combines_axes_per_trigger_over_the_scenario_values_and_drops_refused_points():
    axes = [
        sweep.parse_axis('lowpass.margin_torque=0.01,0.02'),
        sweep.parse_axis('lowpass.min_inter_event_s=0.02,0.6'),  # 0.6 > the heartbeat 0.3: refused
        sweep.parse_axis('state_error.sigma0=1e-4,1e-3'),
    ]
    assert DEMO.trigger == 'lowpass'
    points = sweep.grid(DEMO, axes, ['lowpass', 'state_error'])
    assert [p.trigger for p in points] == ['lowpass'] * 2 + ['state_error'] * 2
    assert points[0].values == {**DEMO.trigger_params, 'margin_torque': 0.01, 'min_inter_event_s': 0.02}
    assert points[2].values == {'sigma0': 1e-4}  # not the scenario's trigger: its defaults
    with pytest.raises(ParameterError, match='not swept: state_error'):
        sweep.grid(DEMO, axes, ['lowpass'])


def _score(saving, ratio, worst=None, steady=None, within=None):
    return {
        'saving_pct': saving,
        'rms_ratio': ratio,
        'rms_ratio_max': worst or ratio,
        'steady_xyz_m_max': steady,
        'share_within_spec': within,
    }


def test_pareto_front_and_choice_under_bounds():
    scores = [_score(50, 1.0), _score(80, 1.05), _score(70, 1.2), _score(90, 1.09, worst=1.3), _score(95, 1.5)]
    assert sweep.pareto(scores) == [0, 1, 3, 4]  # 70 % at 1.2 is beaten by 80 % at 1.05
    assert sweep.choose(scores, sweep.Bounds(1.1, 1.4)) == 3
    assert sweep.choose(scores, sweep.Bounds(1.1, 1.2)) == 1  # 90 % has a run at 1.3
    assert sweep.choose(scores, sweep.Bounds(0.9, 1.0)) is None
    steady = [_score(50, 1.0, steady=[0.1, 0.1, 0.01]), _score(80, 1.0, steady=[0.25, 0.1, 0.01])]
    assert sweep.choose(steady, sweep.Bounds(2, 2, max_steady_xyz_m=(0.2, 0.3, 0.04))) == 0
    within = [_score(50, 1.0, within=1.0), _score(80, 1.0, within=0.98), _score(85, 1.0, within=None)]
    assert sweep.choose(within, sweep.Bounds(2, 2, min_within_spec=0.99)) == 0


def test_one_run_scores_as_the_headless_flight_of_the_same_seed():
    s = DEMO.with_changes(seed=5)
    point = sweep.Point(DEMO.trigger, dict(DEMO.trigger_params))
    rows = sweep.fly_rows(s, point, runs=1, seed=5, duration_s=4.0)
    periodic = sweep.fly_rows(s, None, runs=1, seed=5, duration_s=4.0)
    event = simulate(s, 'event', duration_s=4.0).report()
    base = simulate(s, 'periodic', duration_s=4.0).report()
    sc = sweep.score(rows, periodic)
    assert sc['sent_per_run'] == event['control']['sent'] and sc['samples_per_run'] == event['samples']
    assert sc['heartbeats_per_run'] == event['control']['heartbeats']
    assert sc['saving_pct'] == pytest.approx(100 * (1 - event['control']['sent'] / base['control']['sent']))
    assert sc['rms_m'] == pytest.approx(event['tracking']['rms_m'], rel=1e-12)
    assert sc['rms_ratio'] == pytest.approx(event['tracking']['rms_m'] / base['tracking']['rms_m'], rel=1e-12)
    assert sc['max_ratio'] == pytest.approx(event['tracking']['max_m'] / base['tracking']['max_m'], rel=1e-12)
    assert sc['min_inter_event_s'] == pytest.approx(event['control']['min_inter_event_s'])


def test_rows_are_the_same_noise_under_every_trigger():
    # Common random numbers: a row's noise does not depend on the commands, so a trigger that
    # sends every sample flies each row exactly as periodic does.
    always = sweep.Point(
        'relative', {'delta': 0.0, 'margin_thrust': 0.0, 'margin_torque': 0.0, 'min_inter_event_s': 0.0}
    )
    rows = sweep.fly_rows(DEMO, always, runs=3, seed=2, duration_s=2.0)
    periodic = sweep.fly_rows(DEMO, None, runs=3, seed=2, duration_s=2.0)
    np.testing.assert_array_equal(rows['tracking_rms_m'], periodic['tracking_rms_m'])
    assert len(set(periodic['tracking_rms_m'])) == 3  # and the rows differ from each other
    np.testing.assert_allclose(periodic['min_inter_event_s'], 0.01)
    assert np.all(periodic['sent'] == periodic['samples']) and np.all(periodic['heartbeats'] == 0)
    assert sweep.score(rows, periodic)['saving_pct'] == 0.0


def test_draws_fly_the_monte_carlo_chunks():
    from quad_lab.core import montecarlo as mc

    s = get_scenario('paper001')
    rows = sweep.fly_rows(s, None, runs=3, seed=4, duration_s=1.0, draws=True)
    direct = mc.run_chunk(s, s.outer, s.inner, mc.draw(3, 4), 4, 0, 'periodic', 1.0)
    np.testing.assert_array_equal(rows['ise'], direct['ise'])


def test_parameter_file_is_the_scenarios_attitude_node_with_every_trigger_parameter():
    point = sweep.Point('noise_aware', {'k_sigma': 2.5, 'min_inter_event_s': 0.1})
    params = tuned_parameter_file(DEMO, point)['/**/attitude_controller']['ros__parameters']
    assert params['mode'] == 'event' and params['trigger'] == 'noise_aware'
    assert params['controller'] == 'pd' and params['vehicle'] == 'paper002' and params['rate_hz'] == 100.0
    assert params['noise_aware.k_sigma'] == 2.5 and params['noise_aware.min_inter_event_s'] == 0.1
    assert params['noise_aware.max_silence_s'] == 0.3  # the default, written out
    assert not any(k.startswith('relative.') for k in params)
    assert list(tuned_parameter_file(DEMO, point, 'fleet/uav1')) == ['/fleet/uav1/attitude_controller']


SMALL = [
    '--runs',
    '2',
    '--duration',
    '3',
    '--workers',
    '2',
    '--trigger',
    'relative',
    '--trigger',
    'noise_aware',
    '--grid',
    'relative.margin_torque=0.02,0.04',
    '--grid',
    'noise_aware.k_sigma=3',
    '--grid',
    'noise_aware.min_inter_event_s=0.02,0.1',
]


def test_sweep_command_table_json_and_plot(tmp_path):
    png = tmp_path / 'front.png'
    out = run_quad('sweep', *SMALL, '--plot', str(png))
    assert out.returncode == 0, out.stderr
    assert 'sweep: scenario demo (pd/pd), 2 runs' in out.stdout and 'noise_aware k_sigma=3' in out.stdout
    assert png.stat().st_size > 10_000
    result = json.loads(run_quad('sweep', *SMALL, '--json').stdout)
    assert len(result['points']) == 4 and set(result['pareto']) == {'relative', 'noise_aware'}
    assert result['periodic']['rms_ratio'] == 1.0 and result['periodic']['saving_pct'] == 0.0
    for pt in result['points']:
        assert 0 < pt['saving_pct'] < 100 and pt['rms_ratio'] > 0.5 and len(pt['rms_ratio_per_run']) == 2
    # A larger dead band saves more.
    rel = [pt for pt in result['points'] if pt['trigger'] == 'relative']
    assert rel[1]['saving_pct'] > rel[0]['saving_pct']


def test_sweep_refuses_bad_options_with_one_line():
    for args, message in [
        (['--grid', 'relative.nope=1'], "no parameter 'nope'"),
        (['--grid', 'state_error.sigma0=1e-4'], 'not swept: state_error'),
        (['--max-steady', '0.1,0.2'], 'expected X,Y,Z'),
        (['--min-within-spec', '2'], 'at most 1'),
        (['--controllers', 'pd,rct002'], 'one cascade'),
    ]:
        out = run_quad('sweep', '--runs', '1', '--duration', '1', *args)
        assert out.returncode == 2 and message in out.stderr, (args, out.stderr)
        assert 'Traceback' not in out.stderr


@pytest.mark.graph
def test_tuned_file_starts_the_attitude_node_as_it_is(tmp_path):
    tuned = tmp_path / 'tuned.yaml'
    out = run_quad('tune-trigger', *SMALL, '--max-rms-ratio', '3', '--out', str(tuned))
    assert out.returncode == 0, out.stderr
    assert 'of control messages saved at' in out.stdout and f'parameters: {tuned}' in out.stdout
    text = tuned.read_text()
    assert text.startswith('# Generated by: ./quad tune-trigger') and 'saved at' in text
    params = yaml.safe_load(text)['/**/attitude_controller']['ros__parameters']
    assert params['mode'] == 'event'
    with domain_lease() as dom:
        cmd = [
            executable('quad_attitude_ctl', 'attitude_controller'),
            '--ros-args',
            '--params-file',
            str(tuned),
            '-r',
            '__ns:=/uav7',
        ]
        p = subprocess.Popen(cmd, env=graph_env(dom), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        # Stopped once it has started (a fixed 2.5 s stopped it inside rclpy's import, beside
        # four busy processes), or killed after 60 s.
        killer = threading.Timer(60.0, p.kill)
        killer.start()
        started = []
        for line in p.stdout:
            started.append(line)
            if 'mode event' in line:
                break
        killer.cancel()
        p.send_signal(signal.SIGINT)
        rest, _ = p.communicate(timeout=15)
        log = ''.join(started) + rest
    assert p.returncode == 0, log
    assert f'mode event (trigger {params["trigger"]})' in log


def test_tune_trigger_exits_1_with_the_front_when_nothing_meets_the_bounds():
    out = run_quad('tune-trigger', *SMALL, '--max-rms-ratio', '0.5')
    assert out.returncode == 1
    assert 'no point meets the bounds' in out.stderr and 'tune-trigger wrote nothing' in out.stderr
    assert re.search(r'^ P +\d+\.\d+ +\d', out.stderr, re.MULTILINE)  # the front, to see what can be reached


def test_the_tuned_file_flies_as_the_sweep_scored_it(tmp_path):
    tuned = tmp_path / 'tuned.yaml'
    small = [a if a != '2' else '1' for a in SMALL]  # one run, so the flight below is that run
    out = run_quad('tune-trigger', *small, '--seed', '3', '--max-rms-ratio', '3', '--out', str(tuned), '--json')
    assert out.returncode == 0, out.stderr
    chosen = json.loads(out.stdout)['chosen']
    flown = run_quad('sim', '--mode', 'event', '--seed', '3', '--duration', '3', '--trigger-file', str(tuned), '--json')
    assert flown.returncode == 0, flown.stderr
    report = json.loads(flown.stdout)
    assert report['control']['sent'] == chosen['sent_per_run']
    assert report['tracking']['rms_m'] == pytest.approx(chosen['rms_m'], rel=1e-12)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('/**/attitude_controller:\n  ros__parameters:\n    trigger: relative\n    relative.delta: -1.0\n')
    refused = run_quad('sim', '--mode', 'event', '--trigger-file', str(bad))
    assert refused.returncode == 2 and 'relative.delta=-1.0 is below its minimum' in refused.stderr
    empty = tmp_path / 'plant.yaml'
    empty.write_text('/**/plant:\n  ros__parameters:\n    seed: 1\n')
    refused = run_quad('montecarlo', '--runs', '1', '--mode', 'event', '--trigger-file', str(empty))
    assert refused.returncode == 2 and 'no attitude_controller section' in refused.stderr


def test_pareto_plot_takes_a_json_result_with_diverged_points(tmp_path):
    from quad_lab import sweep_runner

    def point(trigger, saving, ratio, worst):
        return {
            'trigger': trigger,
            'values': {},
            'saving_pct': saving,
            'rms_ratio': ratio,
            'rms_ratio_max': worst,
            'steady_xyz_m_max': None,
            'share_within_spec': None,
        }

    result = {
        'scenario': 'demo',
        'outer': 'pd',
        'inner': 'pd',
        'runs': 2,
        'seed': 1,
        'points': [
            point('relative', 80.0, 1.05, 1.1),
            point('relative', 95.0, None, None),
            point('dynamic', 85.0, 1.2, 1.3),
        ],
        'pareto': {'relative': [0], 'dynamic': [2]},
        'chosen': 0,
        'bounds': {
            'max_rms_ratio': 1.1,
            'max_row_rms_ratio': 1.2,
            'max_steady_xyz_m': [0.2, 0.3, 0.04],
            'min_within_spec': None,
        },
    }
    path = tmp_path / 'front.png'
    sweep_runner.pareto_plot(result, str(path))
    assert path.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
