"""The quad command: help, sim JSON keys, clear errors."""

import json

import pytest
from conftest import run_quad


def test_help_lists_commands_and_scenarios():
    out = run_quad('--help')
    assert out.returncode == 0
    for word in ('sim', 'fly', 'demo', 'paper002', 'demo'):
        assert word in out.stdout
    sim = run_quad('sim', '--help')
    assert sim.returncode == 0 and 'paper002' in sim.stdout and '--mode' in sim.stdout


def test_sim_json_has_the_shared_keys():
    out = run_quad('sim', '--mode', 'event', '--duration', '4', '--json')
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout)
    assert r['scenario'] == 'demo' and r['mode'] == 'event'
    for key in ('rms_m', 'max_m', 'rms_xyz_m', 'steady_state_xyz_m'):
        assert key in r['tracking']
    for key in ('sent', 'events', 'heartbeats', 'min_inter_event_s', 'mean_inter_event_s'):
        assert key in r['control']
    # The CLI prints what the lockstep computes: the same run through the library.
    from quad_lab.core.lockstep import simulate
    from quad_lab.core.scenarios import get_scenario

    direct = simulate(get_scenario('demo'), 'event', duration_s=4.0).report()
    assert r['control'] == direct['control'] and r['tracking']['rms_m'] == direct['tracking']['rms_m']


def test_unknown_scenario_is_one_clear_line():
    out = run_quad('sim', '--scenario', 'nope')
    assert out.returncode == 2
    assert 'Traceback' not in out.stderr and 'nope' in out.stderr


@pytest.mark.parametrize(
    'args,named',
    [
        (('sim', '--duration', '-1'), '--duration'),
        (('sim', '--duration', 'nan'), '--duration'),
        (('sim', '--seed', 'x'), '--seed'),
        (('sim', '--inner', 'nope'), '--inner'),
        (('fly', '--duration', '0'), '--duration'),
        (('fly', '--rtf', '-2'), '--rtf'),
        (('fly', '--sync', '--rtf', '2'), '--sync'),
        (('demo', '--duration', '-3'), '--duration'),
        (('demo', '--scenario', 'nope'), '--scenario'),
        (('replay',), 'bag'),
        (('replay', '/nonexistent/flight'), '/nonexistent/flight'),
        (('replay', 'bags/demo/periodic', '--rate', '0'), '--rate'),
        (('montecarlo', '--runs', '0'), '--runs'),
        (('montecarlo', '--workers', '-1'), '--workers'),
    ],
)
def test_bad_arguments_fail_before_anything_runs_with_the_culprit_named(args, named):
    out = run_quad(*args, timeout=60)
    assert out.returncode == 2, (out.stdout, out.stderr)
    assert 'Traceback' not in out.stderr and named in out.stderr.splitlines()[-1]
    assert out.stdout == ''  # nothing flew, nothing was printed as a result


def test_demo_names_a_node_that_failed_and_shows_the_end_of_its_log(tmp_path, capsys):
    from quad_runner.cli.demo import report_failed_nodes
    from quad_runner.graph import Flight

    (tmp_path / 'plant.log').write_text('started\nTraceback (most recent call last):\nRCLError: refused\n')
    flight = Flight({}, {'attitude_controller': 0, 'plant': 1}, {}, tmp_path)
    assert not report_failed_nodes('event', flight)
    err = capsys.readouterr().err
    assert 'event flight: plant exited with code 1' in err and 'RCLError: refused' in err
    assert 'attitude_controller' not in err
    assert report_failed_nodes('periodic', Flight({}, {'plant': 0}, {}, tmp_path))


def test_a_reader_that_goes_away_ends_the_command_quietly():
    """./quad ... --json | head: the pipe closes before the command prints; exit 0, no traceback."""
    import os
    import subprocess

    from conftest import ROOT

    env = dict(os.environ, QUAD_SKIP_SETUP='1')
    p = subprocess.Popen([str(ROOT / 'quad'), 'scenarios'], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env)
    p.stdout.close()  # no reader left when it writes
    _, err = p.communicate(timeout=120)
    assert p.returncode == 0 and not err.strip(), err.decode()
