"""The launch file and shipped parameter files, for normal ROS 2 installs (ros2 launch / ros2 run)."""

import ast
import os
import signal
import subprocess
from pathlib import Path

import pytest
import yaml
from ament_index_python.packages import get_package_share_directory

from quad_cascade.nodes import CASCADE, RECORDER
from quad_lab.core.scenarios import SCENARIOS, get_scenario
from quad_runner.graph import domain_lease, executable, graph_env

SHARE = Path(get_package_share_directory('quad_bringup'))


@pytest.mark.parametrize('mode', ['periodic', 'event'])
@pytest.mark.parametrize('scenario', sorted(SCENARIOS))
def test_shipped_parameter_files_are_the_scenarios(scenario, mode, capsys):
    """scenario:=S mode:=M of the launch files picks config/S_M.yaml: ./quad params of it."""
    from quad_lab.cli import main

    assert main(['params', '--scenario', scenario, '--mode', mode, '--namespace', '**']) == 0
    shipped = (SHARE / 'config' / f'{scenario}_{mode}.yaml').read_text()
    body = ''.join(line for line in shipped.splitlines(keepends=True) if not line.startswith('#'))
    assert body == capsys.readouterr().out


@pytest.mark.parametrize('name', sorted(p.name for p in (SHARE / 'config').glob('*.yaml')))
def test_every_shipped_file_turns_the_vehicle_fallback_on(name):
    """A user starting from any shipped file gets the safe behaviour on a lost command stream."""
    plant = yaml.safe_load((SHARE / 'config' / name).read_text())['/**/plant']['ros__parameters']
    assert plant['fallback.on_command_loss'] == 'level_descend'


@pytest.mark.parametrize('scenario', sorted(SCENARIOS))
def test_both_files_of_a_scenario_state_its_whole_attitude_configuration(scenario):
    """A live switch periodic -> event flies the scenario's tuned trigger: the periodic file names
    the trigger and its tuned parameters too, and differs from the event file only in mode."""
    s = get_scenario(scenario)
    sections = {}
    for mode in ('periodic', 'event'):
        data = yaml.safe_load((SHARE / 'config' / f'{scenario}_{mode}.yaml').read_text())
        sections[mode] = data['/**/attitude_controller']['ros__parameters']
        assert sections[mode].pop('mode') == mode
        assert sections[mode]['trigger'] == s.trigger
        for key, value in s.trigger_params.items():
            assert sections[mode][f'{s.trigger}.{key}'] == pytest.approx(value), (mode, key)
    assert sections['periodic'] == sections['event']


def _python_launch():
    return ast.parse((SHARE / 'launch' / 'cascade.launch.py').read_text())


def _declared_params(node: str) -> set[str]:
    """The parameters docs/parameters.md lists for node (kept equal to the nodes by test_docs)."""
    text = (Path(__file__).resolve().parents[1] / 'docs' / 'parameters.md').read_text()
    table = text.split(f'#### `{node}`', 1)[1].split('####', 1)[0]
    return {line.split('`')[1] for line in table.splitlines() if line.startswith('| `')} | {'use_sim_time'}


def test_launch_file_starts_the_nodes_of_the_one_list_with_parameters_they_declare():
    """Every Node() of the launch file takes package, executable and name from a NodeSpec of
    quad_cascade.nodes (no literal: a node listed a second time here fails), each installed."""
    calls = [n for n in ast.walk(_python_launch()) if isinstance(n, ast.Call) and getattr(n.func, 'id', '') == 'Node']
    assert len(calls) == 2  # the cascade's nodes, in a loop over CASCADE, and the recorder
    for call in calls:
        for field in ('package', 'executable', 'name'):
            value = next(k.value for k in call.keywords if k.arg == field)
            assert isinstance(value, ast.Attribute) and value.attr == field, ast.unparse(value)
    for spec in (*CASCADE, RECORDER):
        assert os.access(executable(spec.package, spec.executable), os.X_OK), spec
    literal_keys = {k.value for d in ast.walk(_python_launch()) if isinstance(d, ast.Dict) for k in d.keys if k}
    declared = set().union(*(_declared_params(spec.name) for spec in (*CASCADE, RECORDER)))
    assert literal_keys - {spec.name for spec in CASCADE} <= declared, literal_keys


def _launch_args_py() -> set[str]:
    tree = _python_launch()
    calls = [
        n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, 'id', '') == 'DeclareLaunchArgument'
    ]
    return {c.args[0].value for c in calls}


def test_xml_launch_file_takes_the_same_arguments_and_includes_the_python_one():
    import xml.etree.ElementTree as ET

    root = ET.parse(SHARE / 'launch' / 'cascade.launch.xml').getroot()
    assert root.tag == 'launch'
    declared = {a.get('name') for a in root.findall('arg')}
    assert (
        declared
        == _launch_args_py()
        == {
            'mode',
            'scenario',
            'params_file',
            'namespace',
            'use_sim_time',
            'sync',
            'vehicles',
            'spacing',
            'record',
            'bag',
            'lifecycle',
            'reference',
            'dds_transport',
        }
    )
    (include,) = root.findall('include')
    assert include.get('file') == '$(find-pkg-share quad_bringup)/launch/cascade.launch.py'
    assert {a.get('name') for a in include.findall('arg')} == declared
    default = next(a.get('default') for a in root.findall('arg') if a.get('name') == 'params_file')
    for scenario in SCENARIOS:
        for mode in ('periodic', 'event'):
            resolved = default.replace('$(find-pkg-share quad_bringup)', str(SHARE))
            resolved = resolved.replace('$(var scenario)', scenario).replace('$(var mode)', mode)
            assert Path(resolved).is_file(), resolved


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
        # Its first log line says it is up (a busy machine can spend many seconds in the imports).
        first = p.stdout.readline()
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=60)
        out = first + out
    assert p.returncode == 0, out
    assert 'fleet.uav3.attitude_controller' in out
    assert f'controller pd at 100 Hz, mode event (trigger {get_scenario("demo").trigger})' in out


@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_the_launch_file_checks_the_heartbeat_of_its_parameter_file_before_it_starts(mode):
    """launch is not on PyPI: the check it runs (an OpaqueFunction) is called here on the shipped
    files, and the launch file is read to see that it runs it, before the nodes."""
    from quad_cascade.launch_checks import check_params_file

    check_params_file(str(SHARE / 'config' / f'demo_{mode}.yaml'), mode)
    tree = ast.parse((SHARE / 'launch' / 'cascade.launch.py').read_text())
    (cascades,) = [f for f in ast.walk(tree) if isinstance(f, ast.FunctionDef) and f.name == 'cascades']
    calls = [c for c in ast.walk(cascades) if isinstance(c, ast.Call) and isinstance(c.func, ast.Name)]
    check = min(c.lineno for c in calls if c.func.id == 'check_params_file')
    # Every Node is made by a function that cascades calls after the check.
    makers = {f.name for f in ast.walk(tree) if isinstance(f, ast.FunctionDef) and _makes_nodes(f)}
    assert makers == {'vehicle_nodes', 'recorder_node'}
    assert check < min(c.lineno for c in calls if c.func.id in makers)
    opaque = [c for c in ast.walk(tree) if isinstance(c, ast.Call) and getattr(c.func, 'id', '') == 'OpaqueFunction']
    assert [k.value.id for c in opaque for k in c.keywords] == ['cascades']


def _makes_nodes(fn: ast.FunctionDef) -> bool:
    return any(isinstance(c, ast.Call) and getattr(c.func, 'id', '') == 'Node' for c in ast.walk(fn))


def _merged(node) -> dict:
    """A started node's parameters as the node sees them: its files, then its dicts, later ones win."""
    merged = {}
    for p in node.parameters:
        if isinstance(p, dict):
            merged.update(p)
        else:
            for key, section in (yaml.safe_load(Path(p).read_text()) or {}).items():
                if str(key).rsplit('/', 1)[-1] in (node.name, '**'):
                    merged.update((section or {}).get('ros__parameters', {}))
    return merged


def test_the_stack_example_starts_a_managed_cascade_that_follows_its_planner_and_the_stand_ins():
    """Expanded as ros2 launch would (tests/launchstub.py): the cascade of cascade.launch.py with
    STACK_CASCADE_ARGUMENTS, then the stand-in manager and planner, each installed."""
    from launchstub import expand

    from quad_cascade.nodes import STACK_NODES

    started = expand(SHARE / 'launch' / 'stack_example.launch.py', {'namespace': 'uav7'})
    assert [n.name for n in started] == [s.name for s in (*CASCADE, *STACK_NODES)]
    assert {n.namespace for n in started} == {'uav7'}
    params = {n.name: _merged(n) for n in started}
    assert all(params[s.name]['lifecycle'] is True for s in CASCADE)
    assert params['position_controller']['reference'] == 'topic'
    assert params['attitude_controller']['mode'] == 'event'
    for n in started:
        assert os.access(executable(n.package, n.executable), os.X_OK), n


def test_the_cascade_launch_refuses_managed_nodes_on_sync_time_before_it_starts_any():
    from launchstub import expand

    from quad_core.params import ParameterError

    plain = expand(SHARE / 'launch' / 'cascade.launch.py', {'sync': 'true'})
    assert [n.name for n in plain] == [s.name for s in CASCADE]
    with pytest.raises(ParameterError, match='not sync:=true'):
        expand(SHARE / 'launch' / 'cascade.launch.py', {'sync': 'true', 'lifecycle': 'true'})
