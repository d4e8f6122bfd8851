"""Helpers for the bag tests: a recorder process and a publisher node on a private domain."""

from __future__ import annotations

import json
import signal
import subprocess
import time
from contextlib import contextmanager
from pathlib import Path

import rclpy

from quad_runner.graph import domain_lease, executable, graph_env

SPIN_S = 0.01  # the longest one spin of a test's receiver waits for something to arrive


@contextmanager
def ros_domain():
    with domain_lease() as dom:
        ctx = rclpy.Context()
        rclpy.init(context=ctx, domain_id=dom)
        node = rclpy.create_node('bag_test_source', context=ctx)
        try:
            yield dom, node
        finally:
            node.destroy_node()
            rclpy.try_shutdown(context=ctx)


def start(dom: int, package: str, exe: str, params: dict) -> subprocess.Popen:
    args = []
    for k, v in params.items():
        args += ['-p', f'{k}:={json.dumps(v) if isinstance(v, (list, bool)) else v}']
    return subprocess.Popen(
        [executable(package, exe), '--ros-args', *args],
        env=graph_env(dom),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def wait_subscribed(node, topics: list[str], subscriber: str, proc, timeout: float = 20.0) -> None:
    deadline = time.monotonic() + timeout
    while True:
        infos = {t: [i.node_name for i in node.get_subscriptions_info_by_topic(t)] for t in topics}
        if all(subscriber in names for names in infos.values()):
            time.sleep(0.3)
            return
        assert proc.poll() is None, proc.stdout.read()
        assert time.monotonic() < deadline, f'{subscriber} did not subscribe: {infos}'
        time.sleep(0.05)


def stop(proc: subprocess.Popen, sig: int = signal.SIGINT) -> str:
    proc.send_signal(sig)
    out, _ = proc.communicate(timeout=20)
    return out


def tree_state(path: Path) -> dict:
    """Every file under path with its size and mtime (to show nothing was overwritten)."""
    return {str(p): (p.stat().st_size, p.stat().st_mtime_ns) for p in sorted(path.rglob('*')) if p.is_file()}


def spin_until_exit(node, proc: subprocess.Popen, timeout: float = 30.0, stalls: list | None = None) -> str:
    """Spin node while proc runs (and a little after, for the tail); return proc's output.
    stalls: gets, for every spin, how much longer than its timeout it took (s): how late this
    receiver was to take what arrived, the receiving side's health on a busy machine."""
    from rclpy.executors import SingleThreadedExecutor

    ex = SingleThreadedExecutor(context=node.context)
    ex.add_node(node)
    deadline = time.monotonic() + timeout
    spins = 0
    while spins < 20:
        began = time.monotonic()
        ex.spin_once(timeout_sec=SPIN_S)
        if stalls is not None:
            stalls.append(max(0.0, time.monotonic() - began - SPIN_S))
        if proc.poll() is not None or time.monotonic() > deadline:
            spins += 1
    return proc.stdout.read()
