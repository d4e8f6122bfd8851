"""A node whose middleware teardown hangs after its work is done still exits, with its own exit
code and its stacks in the log, before the runner's 10 s stop timeout (docs/reliability.md):
whether the hang lets other Python threads run or holds the interpreter (a C call that keeps
the GIL, as the plant's one hang in rclpy's executor did)."""

import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

from quad_runner.graph import domain_lease, graph_env

pytestmark = pytest.mark.graph

NODE = textwrap.dedent(
    """
    import ctypes
    import time
    from quad_node_framework.node_support import QuadNode, run_node
    class HangsInTeardown(QuadNode):
        def close(self):
            print('work done', flush=True)

        def destroy_node(self):
            # Stands for a middleware call that never returns: one that lets other threads run,
            # or one that keeps the GIL (a PyDLL call does not release it).
            time.sleep(60) if HOLDS_GIL is False else ctypes.PyDLL(None).sleep(60)

    def build():
        node = HangsInTeardown('hangs_in_teardown')
        print('node up', flush=True)
        return node

    raise SystemExit(run_node(build))
    """
)


@pytest.mark.parametrize('holds_gil', [False, True], ids=['releases-gil', 'holds-gil'])
def test_a_node_that_hangs_in_teardown_exits_with_its_code_and_its_stacks(holds_gil):
    with domain_lease() as dom:
        proc = subprocess.Popen(
            [sys.executable, '-c', f'HOLDS_GIL = {holds_gil}\n' + NODE],
            env=graph_env(dom),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        # SIGINT once the node is built: beside six busy processes its imports took over 3 s.
        head = ''
        while proc.poll() is None and 'node up' not in head:
            head += proc.stdout.readline()
        assert proc.poll() is None, head
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=15)
        out = head + out
    took = time.monotonic() - t0
    assert proc.returncode == 0, out
    assert 'work done' in out, out
    # The Python thread says so when it can run; faulthandler's own thread when it cannot.
    assert ('Timeout (0:00:05)!' if holds_gil else 'teardown did not finish in 4 s') in out, out
    assert 'destroy_node' in out  # the stack shows where it hung
    assert took < 9.0, took


def test_the_runner_gives_up_on_a_node_whose_destruction_hangs(capsys):
    from quad_runner.graph import destroy_within

    released = threading.Event()
    started = time.monotonic()
    assert not destroy_within(released.wait, 'a stuck node', wait_s=0.3)
    assert time.monotonic() - started < 5.0
    assert 'destroying a stuck node did not finish within 0.3 s' in capsys.readouterr().err
    released.set()
    assert destroy_within(lambda: None, 'a node', wait_s=5.0)
    assert capsys.readouterr().err == ''
