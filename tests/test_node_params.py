"""Bad parameters stop a node at start with one readable line and a non-zero exit
(docs/parameters.md); good ones start it and SIGINT ends it with 0."""

import os
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest
from conftest import run_quad

from quad_cascade.nodes import cascade_node
from quad_runner.graph import domain_lease, executable, graph_env

pytestmark = pytest.mark.graph


def _run(node: str, *params: str, timeout: float = 30) -> subprocess.CompletedProcess:
    spec = cascade_node(node)
    with domain_lease() as dom:
        return subprocess.run(
            [executable(spec.package, spec.executable), '--ros-args', *[a for p in params for a in ('-p', p)]],
            env=graph_env(dom),
            capture_output=True,
            text=True,
            timeout=timeout,
        )


@pytest.mark.parametrize(
    'node,param,needle',
    [
        ('position_controller', 'pd.kp_xy:=-1.0', 'pd.kp_xy'),
        ('position_controller', 'rct002.k1:=[-0.05, 0.05, 2.5]', 'rct002.k1'),
        ('attitude_controller', 'pd.kd_rp:=-3.0', 'pd.kd_rp'),
        ('attitude_controller', 'rate_hz:=0.0', 'rate_hz'),
        ('position_controller', 'rate_hz:=0.0', 'rate_hz'),
        ('plant', 'odom_rate_hz:=0.0', 'odom_rate_hz'),
        ('attitude_controller', 'controller:=nope', 'controller'),
        ('attitude_controller', 'mode:=sometimes', 'mode'),
        ('plant', 'vehicle:=nope', 'vehicle'),
        ('plant', 'noise.angle_std:=-0.1', 'noise.angle_std'),
        ('plant', 'control_reliability:=sometimes', 'control_reliability'),
        ('attitude_controller', 'envelope.max_tilt_rad:=3.0', 'envelope.max_tilt_rad'),
        # In event mode, a heartbeat the plant's command timeout (1 s by default) would not wait for.
        ('attitude_controller', 'relative.max_silence_s:=1.5', 'not shorter than the plant command_timeout_s'),
    ],
)
def test_bad_parameter_exits_nonzero_with_one_line(node, param, needle):
    needs = {'pd.': ('controller:=pd',), 'relative.': ('mode:=event',)}
    extra = next((v for prefix, v in needs.items() if param.startswith(prefix)), ())
    out = _run(node, param, *extra)
    assert out.returncode == 2, out.stderr
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, out.stderr
    assert needle in lines[0] and 'Traceback' not in out.stderr


@pytest.mark.parametrize('scenario', ['paper002', 'paper000_dg'])
def test_plant_takes_the_model_uncertainty_of_a_scenario(scenario, tmp_path):
    """Scalar (paper002) and per-axis (paper000_dg: torque gains 0.5 / 0.7 / 0.6) scale factors."""
    params = tmp_path / 'params.yaml'
    out = run_quad('params', '--scenario', scenario)
    assert out.returncode == 0, out.stderr
    params.write_text(out.stdout)
    assert 'scale.' in out.stdout
    with domain_lease() as dom:
        p = subprocess.Popen(
            [executable('quad_plant', 'plant'), '--ros-args', '--params-file', str(params)],
            env=graph_env(dom),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        try:
            # Up once it logs its start: the imports alone took over 2 s beside four busy processes.
            first = _first_line(p, 60.0)
            assert p.poll() is None and 'holding until the first control command' in first, first
            p.send_signal(signal.SIGINT)
            log, _ = p.communicate(timeout=15)
        finally:
            if p.poll() is None:
                os.kill(p.pid, signal.SIGKILL)
    assert p.returncode == 0, log


def test_a_per_axis_scale_needs_one_or_three_factors():
    out = _run('plant', 'scale.torque_gain:=[0.5, 0.7]')
    assert out.returncode == 2 and 'scale.torque_gain needs 1 or 3 factors, got 2' in out.stderr, out.stderr


def _installed_executables() -> list[tuple[str, str]]:
    """What `ros2 pkg executables` lists: lib/<package>/<executable> of every installed package."""
    from ament_index_python.packages import get_package_prefix, get_packages_with_prefixes

    found = []
    for pkg in sorted(p for p in get_packages_with_prefixes() if p.startswith('quad_')):
        lib = Path(get_package_prefix(pkg)) / 'lib' / pkg
        found += [(pkg, f.name) for f in sorted(lib.iterdir())] if lib.is_dir() else []
    return found


def _first_line(p: subprocess.Popen, timeout: float) -> str:
    """The first line p writes, or '' if it writes none within timeout (or exits first)."""
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.append(p.stdout.readline()), daemon=True)
    reader.start()
    reader.join(timeout)
    return lines[0] if lines else ''


def test_every_installed_executable_starts_and_stops_cleanly(tmp_path):
    from conftest import ROOT

    found = _installed_executables()
    assert ('quad_cascade', 'vehicle') in found and ('quad_bag', 'player') in found and len(found) == 9
    assert ('quad_cascade', 'lifecycle_manager') in found and ('quad_cascade', 'example_planner') in found
    args = {
        'recorder': ['--ros-args', '-p', f'output:={tmp_path / "rec"}'],
        'player': ['--ros-args', '-p', f'bag:={ROOT / "bags" / "demo" / "event"}', '-p', 'loop:=true'],
    }
    for pkg, exe in found:
        if exe == 'quad':
            out = subprocess.run([executable(pkg, exe), '--help'], capture_output=True, text=True, timeout=60)
            assert out.returncode == 0 and 'usage: quad' in out.stdout
            continue
        with domain_lease() as dom:
            p = subprocess.Popen(
                [executable(pkg, exe), *args.get(exe, [])],
                env=graph_env(dom),
                stdout=subprocess.PIPE,
                stderr=subprocess.STDOUT,
                text=True,
            )
            try:
                # Its first log line says it is up (on a busy machine the imports alone can take
                # seconds: a Ctrl-C before that is a KeyboardInterrupt in an import, not a stop).
                first = _first_line(p, timeout=60.0)
                assert first and p.poll() is None, (exe, first, p.poll())
                time.sleep(0.5)
                p.send_signal(signal.SIGINT)
                rest, _ = p.communicate(timeout=15)
                out = first + rest
            finally:
                if p.poll() is None:
                    os.kill(p.pid, signal.SIGKILL)
        assert p.returncode == 0 and 'Traceback' not in out, (exe, out)


def test_a_best_effort_control_subscription_is_refused_on_synchronous_time():
    out = _run('plant', 'control_reliability:=best_effort', 'sync:=true', 'use_sim_time:=true')
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert out.returncode == 2 and len(lines) == 1 and 'control_reliability' in lines[0], out.stderr
