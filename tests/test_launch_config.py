"""The launch file and shipped parameter files, for normal ROS 2 installs (ros2 launch / ros2 run)."""

import ast
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_share_directory
from conftest import run_quad

from quad_bringup.core.scenarios import get_scenario
from quad_bringup.graph import domain_lease, executable, graph_env

SHARE = Path(get_package_share_directory('quad_bringup'))


@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_shipped_parameter_files_are_the_demo_scenario(mode):
    out = run_quad('params', '--scenario', 'demo', '--mode', mode, '--namespace', '**')
    assert out.returncode == 0, out.stderr
    shipped = (SHARE / 'config' / f'demo_{mode}.yaml').read_text()
    body = ''.join(line for line in shipped.splitlines(keepends=True) if not line.startswith('#'))
    assert body == out.stdout


def test_launch_file_starts_the_three_executables():
    source = (SHARE / 'launch' / 'cascade.launch.py').read_text()
    tree = ast.parse(source)
    calls = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, 'id', '') == 'Node']
    found = {(kw_value(c, 'package'), kw_value(c, 'executable')) for c in calls}
    assert found == {
        ('quad_plant', 'plant'),
        ('quad_position_ctl', 'position_controller'),
        ('quad_attitude_ctl', 'attitude_controller'),
    }
    for pkg, exe in found:
        assert os.access(executable(pkg, exe), os.X_OK)


def kw_value(call, name):
    return next(k.value.value for k in call.keywords if k.arg == name)


@pytest.mark.graph
def test_parameter_file_applies_under_any_namespace():
    with domain_lease() as dom:
        cmd = [
            executable('quad_attitude_ctl', 'attitude_controller'),
            '--ros-args',
            '--params-file',
            str(SHARE / 'config' / 'demo_event.yaml'),
            '-r',
            '__ns:=/fleet/uav3',
        ]
        p = subprocess.Popen(cmd, env=graph_env(dom), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        time.sleep(2.5)
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=15)
    assert p.returncode == 0, out
    assert 'fleet.uav3.attitude_controller' in out
    assert f'controller pd at 100 Hz, mode event (trigger {get_scenario("demo").trigger})' in out


@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_the_launch_file_checks_the_heartbeat_of_its_parameter_file_before_it_starts(mode):
    """launch is not on PyPI: the check it runs (an OpaqueFunction) is called here on the shipped
    files, and the launch file is read to see that it runs it, before the nodes."""
    from quad_bringup.launch_checks import check_params_file

    check_params_file(str(SHARE / 'config' / f'demo_{mode}.yaml'), mode)
    tree = ast.parse((SHARE / 'launch' / 'cascade.launch.py').read_text())
    names = [n.id for n in ast.walk(tree) if isinstance(n, ast.Name)]
    assert 'check_params_file' in (n.names[0].name for n in ast.walk(tree) if isinstance(n, ast.ImportFrom))
    assert 'OpaqueFunction' in names
    assert names.index('OpaqueFunction') < names.index('Node', names.index('OpaqueFunction'))
