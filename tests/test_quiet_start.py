"""A signal at any moment of a node's start-up ends it quietly (docs/reliability.md): SIGINT or
SIGTERM while it still imports rclpy and its kernels, while it builds itself, or once it runs,
exits 0 with no traceback (quad_node_framework/quiet_start.py). Not covered: the interpreter's
own start-up before the node's script runs (about 0.2 s here, most of it the ROS wheels' site
bootstrap), where a signal meets Python's defaults; the instants are therefore taken from what
the process has loaded, not from the clock."""

import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

from quad_cascade.nodes import CASCADE, RECORDER, VEHICLE
from quad_runner.graph import domain_lease, executable, graph_env

pytestmark = pytest.mark.graph

NODES = [*CASCADE, VEHICLE, RECORDER]
# While it imports rclpy (its C library is mapped: the script is running the node's imports),
# and once it said it runs (its first log line).
INSTANTS = ('importing', 'running')
EXIT_WAIT_S = 120.0  # a node that ignores the signal fails here, however loaded the machine


def _has_loaded(pid: int, library: str) -> bool:
    try:
        return library in Path(f'/proc/{pid}/maps').read_text()
    except OSError:
        return False


def _signal_at(spec, signum: int, instant: str, tmp_path) -> subprocess.CompletedProcess:
    args = [executable(spec.package, spec.executable)]
    if spec is RECORDER:
        args += ['--ros-args', '-p', f'output:={tmp_path / "bag"}']
    with domain_lease() as dom:
        proc = subprocess.Popen(args, env=graph_env(dom), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        said: list[str] = []
        readers = [threading.Thread(target=lambda s=s: said.extend(s), daemon=True) for s in (proc.stdout, proc.stderr)]
        for r in readers:
            r.start()
        if instant == 'importing':
            while proc.poll() is None and not _has_loaded(proc.pid, 'librcl'):
                time.sleep(0.002)
        else:
            while not any('[INFO]' in line for line in said) and proc.poll() is None:
                time.sleep(0.02)
        proc.send_signal(signum)
        try:
            code = proc.wait(timeout=EXIT_WAIT_S)
        finally:
            proc.kill()
        for r in readers:
            r.join(10)
        return subprocess.CompletedProcess(args, code, '', ''.join(said))


@pytest.mark.parametrize('spec', NODES, ids=[s.executable for s in NODES])
def test_a_signal_during_start_up_exits_0_quietly(spec, tmp_path):
    for signum in (signal.SIGINT, signal.SIGTERM):
        for instant in INSTANTS:
            out = _signal_at(spec, signum, instant, tmp_path / f'{signum.name}_{instant}')
            where = f'{spec.executable} {signum.name} {instant}'
            assert out.returncode == 0, (where, out.stderr)
            assert 'Traceback' not in out.stderr and 'KeyboardInterrupt' not in out.stderr, (where, out.stderr)
            if instant == 'importing':  # nothing built yet: nothing said
                assert not out.stderr.strip(), (where, out.stderr)
