"""The Monte Carlo on a real Dask cluster (docs/scaling.md): a ``dask scheduler`` and two
``dask worker`` processes on localhost, started here; the runs equal the local run whatever the
chunking, and a worker killed mid-run only costs time."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import run_quad

from quad_lab import mc_runner
from quad_lab.chunk_backends import BackendError, run_chunks
from quad_lab.core import montecarlo as mc
from quad_lab.core.scenarios import get_scenario

DASK = str(Path(sys.executable).with_name('dask'))
RUNS, SEED, DURATION_S = 200, 7, 3.0


@pytest.fixture
def cluster(tmp_path):
    """(scheduler address, {worker name: process}); every process stopped at the end."""
    info = tmp_path / 'scheduler.json'
    procs: list[subprocess.Popen] = []

    def start(*args: str) -> subprocess.Popen:
        log = open(tmp_path / f'{args[0]}-{len(procs)}.log', 'w')  # noqa: SIM115 (closed with the process)
        p = subprocess.Popen([DASK, *args], stdout=log, stderr=subprocess.STDOUT, cwd=tmp_path, env=os.environ.copy())
        procs.append(p)
        return p

    start('scheduler', '--host', '127.0.0.1', '--port', '0', '--no-dashboard', '--scheduler-file', str(info))
    deadline = time.monotonic() + 60
    while not info.exists() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert info.exists(), 'the dask scheduler did not start within 60 s'
    address = json.loads(info.read_text())['address']
    workers = {
        name: start(
            'worker',
            address,
            '--name',
            name,
            '--nthreads',
            '1',
            '--no-nanny',
            '--no-dashboard',
            '--local-directory',
            str(tmp_path / name),
        )
        for name in ('w1', 'w2')
    }
    try:
        yield address, workers
    finally:
        for p in procs:
            if p.poll() is None:
                p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()


def _wait_for_workers(address: str, n: int):
    from distributed import Client

    client = Client(address, timeout=30)
    client.wait_for_workers(n, timeout=60)
    return client


def _local(chunk_runs: int | None = None) -> dict:
    s = get_scenario('paper001')
    return mc_runner.run(
        s, mc.parse_controllers('hinf001', s), RUNS, SEED, duration_s=DURATION_S, progress=False,
        backend='processes', chunk_runs=chunk_runs,
    )  # fmt: skip


def _assert_same_runs(a: dict, b: dict) -> None:
    for key in a['_per_run']['hinf001']:
        np.testing.assert_array_equal(a['_per_run']['hinf001'][key], b['_per_run']['hinf001'][key], err_msg=key)


@pytest.fixture(scope='module')
def local_run() -> dict:
    return _local()


def test_a_run_is_the_same_whatever_the_chunking_and_backend(local_run):
    # Per-run seeds: 10 chunks of 20 runs fly each run as one chunk of all 200 does.
    _assert_same_runs(local_run, _local(chunk_runs=20))


def test_runs_on_a_cluster_equal_the_local_run_even_when_a_worker_dies(cluster, local_run):
    address, workers = cluster
    monitor = _wait_for_workers(address, 2)
    s = get_scenario('paper001')
    killed: dict = {}

    # Nested, so that it travels to the scheduler by value (this module is not importable there).
    def states(dask_scheduler) -> dict:
        tasks = [t for key, t in dask_scheduler.tasks.items() if str(key).startswith('quad-chunk-')]
        return {
            'done': sum(t.state == 'memory' for t in tasks),
            'processing': {t.processing_on.name for t in tasks if t.processing_on is not None},
        }

    def kill_w1_mid_run() -> None:
        deadline = time.monotonic() + 300
        while time.monotonic() < deadline:
            try:
                state = monitor.run_on_scheduler(states)
            except Exception as e:  # reported by the assertion below
                killed['error'] = repr(e)
                return
            if state['done'] >= 2 and 'w1' in state['processing']:
                workers['w1'].kill()
                killed.update(state)
                return
            time.sleep(0.05)

    watcher = threading.Thread(target=kill_w1_mid_run, daemon=True)
    watcher.start()
    on_cluster = mc_runner.run(
        s, mc.parse_controllers('hinf001', s), RUNS, SEED, duration_s=DURATION_S, progress=False,
        scheduler=address, chunk_runs=20,
    )  # fmt: skip
    watcher.join(timeout=10)
    assert killed and 'error' not in killed, f'w1 was never seen flying a chunk after two were done: {killed}'
    assert workers['w1'].wait(timeout=10) == -signal.SIGKILL
    assert killed['done'] < 10, 'the kill came after the last chunk'
    assert on_cluster['backend'] == 'dask'
    _assert_same_runs(on_cluster, local_run)
    # The workers run the pure core: nothing of ROS was imported there.
    assert monitor.run(lambda: 'rclpy' in sys.modules) == dict.fromkeys(monitor.scheduler_info()['workers'], False)
    monitor.close()


def test_an_unreachable_scheduler_is_one_line(monkeypatch):
    monkeypatch.setenv('DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT', '2s')
    out = run_quad('montecarlo', '--runs', '2', '--duration', '0.1', '--scheduler', 'tcp://127.0.0.1:9')
    assert out.returncode == 1
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and 'no Dask scheduler answers at tcp://127.0.0.1:9' in lines[0], out.stderr


def test_a_scheduler_with_the_processes_backend_is_refused():
    out = run_quad('montecarlo', '--runs', '2', '--backend', 'processes', '--scheduler', 'tcp://127.0.0.1:9')
    assert out.returncode == 1 and 'needs the dask backend' in out.stderr, out.stderr


_HELD = threading.Lock()


def _chunk_taking_the_lock(args: int, report) -> int:
    with _HELD:  # a worker forked from this process would copy the lock held and wait forever
        return args * 2


@pytest.mark.timeout(120)
@pytest.mark.parametrize('backend', ['processes', 'dask'])
def test_workers_start_clean_while_a_thread_of_this_process_holds_a_lock(backend):
    release = threading.Event()
    holder = threading.Thread(target=lambda: (_HELD.acquire(), release.wait(), _HELD.release()), daemon=True)
    holder.start()
    try:
        while not _HELD.locked():
            time.sleep(0.01)
        results, ran = run_chunks(_chunk_taking_the_lock, [1, 2, 3], [1.0, 1.0, 1.0], backend, workers=2)
    finally:
        release.set()
        holder.join(timeout=5)
    assert results == [2, 4, 6] and ran['backend'] == backend


def _chunk_that_hangs(args: int, report) -> int:
    report(0.5)
    time.sleep(3600)
    return args


@pytest.mark.timeout(120)
@pytest.mark.parametrize('backend', ['processes', 'dask'])
def test_a_hung_worker_ends_the_study_with_one_line_and_no_process_left(backend):
    before = {p.pid for p in multiprocessing.active_children()}
    started = time.monotonic()
    with pytest.raises(BackendError, match=r'no chunk made progress for 3 s \(2 of 2 unfinished\): a worker hangs'):
        run_chunks(_chunk_that_hangs, [1, 2], [1.0, 1.0], backend, workers=2, stall_timeout_s=3.0)
    assert time.monotonic() - started < 60
    deadline = time.monotonic() + 20
    while {p.pid for p in multiprocessing.active_children()} - before and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not {p.pid for p in multiprocessing.active_children()} - before
