"""Bad parameters stop a node at start with one readable line and a non-zero exit
(docs/parameters.md); good ones start it and SIGINT ends it with 0."""

import os
import signal
import subprocess
import time

import pytest

from quad_bringup.graph import domain_lease, executable, graph_env

pytestmark = pytest.mark.graph

NODES = {
    'plant': ('quad_plant', 'plant'),
    'position_controller': ('quad_position_ctl', 'position_controller'),
    'attitude_controller': ('quad_attitude_ctl', 'attitude_controller'),
}


def _run(node: str, *params: str, timeout: float = 30) -> subprocess.CompletedProcess:
    pkg, exe = NODES[node]
    with domain_lease() as dom:
        return subprocess.run(
            [executable(pkg, exe), '--ros-args', *[a for p in params for a in ('-p', p)]],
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
    ],
)
def test_bad_parameter_exits_nonzero_with_one_line(node, param, needle):
    extra = ('controller:=pd',) if param.startswith('pd.') else ()
    out = _run(node, param, *extra)
    assert out.returncode == 2, out.stderr
    lines = [line for line in out.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, out.stderr
    assert needle in lines[0] and 'Traceback' not in out.stderr


@pytest.mark.parametrize('node', sorted(NODES))
def test_node_starts_and_exits_zero_on_sigint(node):
    pkg, exe = NODES[node]
    with domain_lease() as dom:
        p = subprocess.Popen(
            [executable(pkg, exe)], env=graph_env(dom), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        try:
            time.sleep(2.0)
            assert p.poll() is None, p.stdout.read()
            p.send_signal(signal.SIGINT)
            out, _ = p.communicate(timeout=15)
        finally:
            if p.poll() is None:
                os.kill(p.pid, signal.SIGKILL)
    assert p.returncode == 0, out
    assert 'Traceback' not in out
