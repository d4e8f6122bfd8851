"""Parts from another package (docs/architecture.md, "Parts from your own package"): a throw-away
package with one trigger, installed into a folder of its own, announces it in the
``quad_cascade.triggers`` entry-point group; the lab and the nodes then fly it by name, headless
and over the graph, and one that takes a built-in name is refused in one line."""

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from conftest import run_quad

TRIGGER_MODULE = '''
"""Send when the torque change since the last send exceeds a norm bound (a lab's own rule)."""

from dataclasses import dataclass

import numpy as np

from quad_attitude_ctl.core.triggers.base import TRIGGERS, Trigger, TriggerParams
from quad_core.params import param


@TRIGGERS.register
class TorqueNorm(Trigger):
    name = {name!r}
    description = 'send when ||tau - tau_held|| >= bound'

    @dataclass
    class Params(TriggerParams):
        bound: float = param(0.02, 'torque change that fires (N m)', 0.0, 1e3)
        max_silence_s: float = param(0.25, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def fires(self, u, held, x, error):
        return np.linalg.norm(u[:, 1:] - held[:, 1:], axis=1) >= self.p.bound
'''


def install_trigger_package(tmp_path: Path, name: str) -> Path:
    """Write and pip-install (into a folder of its own) a package whose trigger is called name;
    returns the folder, to put on PYTHONPATH."""
    src = tmp_path / 'pkg'
    (src / 'lab_triggers').mkdir(parents=True)
    (src / 'lab_triggers' / '__init__.py').write_text('')
    (src / 'lab_triggers' / 'torque_norm.py').write_text(TRIGGER_MODULE.format(name=name))
    (src / 'setup.py').write_text(
        textwrap.dedent(f"""
        from setuptools import setup

        setup(
            name='lab-triggers',
            version='0.1',
            packages=['lab_triggers'],
            entry_points={{'quad_cascade.triggers': ['{name} = lab_triggers.torque_norm']}},
        )
        """)
    )
    site = tmp_path / 'site'
    pip = [sys.executable, '-m', 'pip', 'install', '-q', '--no-deps', '--no-build-isolation', '--no-index']
    out = subprocess.run([*pip, '--target', str(site), str(src)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    return site


@pytest.fixture
def lab_trigger(tmp_path, monkeypatch):
    site = install_trigger_package(tmp_path, 'torque_norm')
    monkeypatch.setenv('PYTHONPATH', os.pathsep.join(filter(None, [str(site), os.environ.get('PYTHONPATH')])))
    params = tmp_path / 'torque_norm.yaml'
    section = {'trigger': 'torque_norm', 'torque_norm.bound': 0.01}
    params.write_text(yaml.safe_dump({'/**/attitude_controller': {'ros__parameters': section}}))
    return params


def _sim(params: Path, duration_s: float) -> dict:
    out = run_quad(
        'sim',
        '--scenario',
        'demo',
        '--mode',
        'event',
        '--trigger-file',
        str(params),
        '--duration',
        str(duration_s),
        '--json',
    )
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)['control']


def test_a_trigger_from_another_package_flies_headless_by_name(lab_trigger):
    control = _sim(lab_trigger, 3.0)
    assert control['sent'] > 0 and control['events'] > 0, control
    # Its rule, not another's: a looser bound sends fewer.
    lab_trigger.write_text(lab_trigger.read_text().replace('0.01', '0.2'))
    assert _sim(lab_trigger, 3.0)['events'] < control['events']
    described = run_quad('describe')
    assert described.returncode == 0 and 'torque_norm.bound' in described.stdout


@pytest.mark.graph
def test_a_trigger_from_another_package_flies_over_the_graph_as_headless(lab_trigger, tmp_path):
    """Through ./quad fly, as a user would: the command and the nodes it starts find the trigger."""
    headless = _sim(lab_trigger, 2.0)
    args = ['--scenario', 'demo', '--mode', 'event', '--trigger-file', str(lab_trigger), '--duration', '2']
    out = run_quad('fly', *args, '--sync', '--workdir', str(tmp_path / 'run'), '--json')
    assert out.returncode == 0, out.stderr
    control = json.loads(out.stdout)['control']
    assert (control['sent'], control['events']) == (headless['sent'], headless['events']), (control, headless)


def test_a_plugin_that_takes_a_built_in_name_is_refused_in_one_line(tmp_path, monkeypatch):
    site = install_trigger_package(tmp_path, 'lowpass')
    monkeypatch.setenv('PYTHONPATH', os.pathsep.join(filter(None, [str(site), os.environ.get('PYTHONPATH')])))
    out = run_quad('sim', '--scenario', 'demo', '--mode', 'event', '--duration', '0.1')
    assert out.returncode == 2, (out.stdout, out.stderr)
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "trigger 'lowpass' of lab_triggers.torque_norm would shadow" in lines[0], out.stderr


def _quad_json(*args: str) -> dict:
    out = run_quad(*args, '--json')
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout)


def test_a_trigger_from_another_package_is_a_name_in_the_monte_carlo_the_sweep_and_replay(lab_trigger, tmp_path):
    """Its rule in each: a looser bound sends fewer. The Monte Carlo on a Dask cluster (workers
    are fresh processes: they find the plugin as the command does), the sweep on forked workers."""
    short = ('--scenario', 'demo', '--duration', '2', '--workers', '1')
    sent = {}
    for bound in ('0.01', '0.2'):
        lab_trigger.write_text(
            yaml.safe_dump(
                {
                    '/**/attitude_controller': {
                        'ros__parameters': {'trigger': 'torque_norm', 'torque_norm.bound': float(bound)}
                    }
                }
            )
        )
        mc = _quad_json('montecarlo', *short, '--runs', '4', '--mode', 'event', '--trigger-file', str(lab_trigger))
        sent[bound] = mc['controllers']['pd']['control']['sent']
    assert 0 < sent['0.2'] < sent['0.01'], sent
    sweep = _quad_json(
        'sweep',
        *short,
        '--runs',
        '2',
        '--backend',
        'processes',
        '--trigger',
        'torque_norm',
        '--grid',
        'torque_norm.bound=0.01,0.2',
    )
    points = {p['values']['bound']: p for p in sweep['points'] if p['trigger'] == 'torque_norm'}
    assert points[0.2]['sent_per_run'] < points[0.01]['sent_per_run'], points
    bag = Path(__file__).resolve().parents[1] / 'bags' / 'demo' / 'periodic'
    would = {
        b: _quad_json('replay', str(bag), '--trigger', 'torque_norm', '--trigger-param', f'bound={b}')['would_send']
        for b in ('0.01', '0.2')
    }
    assert would['0.01']['sent'] > would['0.2']['sent'] > 0, would
