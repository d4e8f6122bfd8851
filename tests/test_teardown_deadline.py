"""A node whose middleware teardown hangs after its work is done still exits, with its own exit
code and its stacks in the log, before the runner's 10 s stop timeout (docs/reliability.md)."""

import signal
import subprocess
import sys
import textwrap
import time

import pytest

from quad_bringup.graph import domain_lease, graph_env

pytestmark = pytest.mark.graph

NODE = textwrap.dedent(
    """
    import time
    from quad_msgs_util.node_support import QuadNode, run_node

    class HangsInTeardown(QuadNode):
        def close(self):
            print('work done', flush=True)

        def destroy_node(self):
            time.sleep(60)  # stands for a middleware call that never returns

    raise SystemExit(run_node(lambda: HangsInTeardown('hangs_in_teardown')))
    """
)


def test_a_node_that_hangs_in_teardown_exits_with_its_code_and_its_stacks():
    with domain_lease() as dom:
        proc = subprocess.Popen(
            [sys.executable, '-c', NODE],
            env=graph_env(dom),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        time.sleep(3.0)
        assert proc.poll() is None
        t0 = time.monotonic()
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=15)
    took = time.monotonic() - t0
    assert proc.returncode == 0, out
    assert 'work done' in out and 'teardown did not finish in 4 s' in out, out
    assert 'destroy_node' in out  # the stack shows where it hung
    assert took < 9.0, took
