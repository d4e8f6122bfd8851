"""Where the chunks of a Monte Carlo or a sweep fly: on a Dask cluster (an embedded local one
sized to the machine, or an existing scheduler), or on local worker processes.

Every chunk is a pure function of its inputs (per-run seeds, docs/scaling.md), so a result does
not depend on the backend, the number of workers or which worker a chunk landed on; a chunk
whose worker died is simply flown again elsewhere. Nothing here imports ROS: a Dask worker needs
only the pure core.
"""

from __future__ import annotations

import concurrent.futures as futures
import contextlib
import logging
import multiprocessing
import os
import resource
import time
from collections.abc import Callable, Sequence
from multiprocessing import forkserver
from typing import Any

from quad_lab.errors import CommandError

BACKENDS = ('dask', 'processes')
PROGRESS_TOPIC = 'quad-chunk-progress'
# A chunk reports its progress every simulated second, a few seconds of wall time for 500 runs on a
# slow machine, so minutes without any is a worker that hangs, not one that is slow.
STALL_TIMEOUT_S = 300.0

# fn(args, report) -> result; report(fraction of the chunk done) may be called any number of times.
ChunkFn = Callable[[Any, Callable[[float], None]], Any]
Progress = Callable[[float], None]


class BackendError(CommandError):
    """A backend that cannot start (no Dask installed, a scheduler that does not answer)."""


def scheduler_address(explicit: str | None) -> str | None:
    """--scheduler, else the address Dask users set (DASK_SCHEDULER_ADDRESS, or
    ``scheduler-address`` in their Dask config), else None: an embedded local cluster."""
    if explicit:
        return explicit
    env = os.environ.get('DASK_SCHEDULER_ADDRESS')
    if env:
        return env
    try:
        import dask
    except ImportError:
        return None
    return dask.config.get('scheduler-address', None)


def run_chunks(
    fn: ChunkFn,
    jobs: Sequence[Any],
    weights: Sequence[float],
    backend: str = 'dask',
    workers: int | None = None,
    scheduler: str | None = None,
    on_progress: Progress | None = None,
    stall_timeout_s: float = STALL_TIMEOUT_S,
) -> tuple[list[Any], dict[str, Any]]:
    """fn of every job, in job order, and what ran them ({'backend', 'workers', 'peak_worker_rss_mb'}).
    on_progress(fraction of the whole work done, weighted by weights) about twice a second.
    BackendError when no chunk progressed for stall_timeout_s (0: wait for ever); the workers of
    the local backends are stopped then, and on any other exception (Ctrl-C) too."""
    if backend not in BACKENDS:
        raise BackendError(f'unknown backend {backend!r}: one of {", ".join(BACKENDS)}')
    if backend == 'processes' and scheduler:
        raise BackendError(f'--scheduler {scheduler} needs the dask backend, not processes')
    if not jobs:
        return [], {'backend': backend, 'workers': 0, 'peak_worker_rss_mb': 0.0}
    total = float(sum(weights))
    done = [0.0] * len(jobs)
    stall = _StallWatch(done, stall_timeout_s)

    def progress() -> None:
        if on_progress is not None:
            on_progress(sum(w * min(max(d, 0.0), 1.0) for w, d in zip(weights, done)) / total)
        stall.check()

    if backend == 'processes':
        return _run_processes(fn, jobs, workers, done, progress)
    return _run_dask(fn, jobs, workers, scheduler_address(scheduler), done, progress)


class _StallWatch:
    """Raises BackendError once the chunks' progress has not moved for stall_s."""

    def __init__(self, done: list[float], stall_s: float) -> None:
        self.done, self.stall_s = done, stall_s
        self.seen, self.since = list(done), time.monotonic()

    def check(self) -> None:
        now = time.monotonic()
        if self.done != self.seen:
            self.seen, self.since = list(self.done), now
        elif self.stall_s > 0 and now - self.since > self.stall_s:
            left = sum(1 for d in self.done if d < 1.0)
            raise BackendError(
                f'no chunk made progress for {self.stall_s:g} s ({left} of {len(self.done)} unfinished): a worker hangs'
            )


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


_shared_progress: Any = None


def _init_process(shared: Any) -> None:
    global _shared_progress
    _shared_progress = shared


def _process_task(fn: ChunkFn, index: int, args: Any) -> tuple[int, Any, float]:
    def report(fraction: float) -> None:
        _shared_progress[index] = fraction

    result = fn(args, report)
    report(1.0)
    return index, result, _peak_rss_mb()


def _worker_context(fn: ChunkFn) -> multiprocessing.context.BaseContext:
    """The forkserver context, its server started with fn's module (and numpy, Dask) imported.

    Not fork: forking a process that runs threads (Dask's event loop, a progress bar, a test
    runner's leftovers) copies locks those threads held, and a child that needs one waits forever
    (a Monte Carlo hung 900 s in CI on forked Dask workers). The forkserver is a fresh interpreter
    with one thread; workers fork from it, so they still start with the imports and the compiled
    kernels in place, which spawned workers would load again each (docs/scaling.md)."""
    ctx = multiprocessing.get_context('forkserver')
    ctx.set_forkserver_preload(['numpy', 'distributed', fn.__module__])
    forkserver.ensure_running()  # once per process; later preload lists are not used
    return ctx


def _run_processes(
    fn: ChunkFn, jobs: Sequence[Any], workers: int | None, done: list[float], progress: Callable[[], None]
) -> tuple[list[Any], dict[str, Any]]:
    n = max(1, min(workers or os.cpu_count() or 1, len(jobs)))
    ctx = _worker_context(fn)
    shared = ctx.Array('d', len(jobs), lock=False)
    results: list[Any] = [None] * len(jobs)
    peak = 0.0
    before = set(multiprocessing.active_children())
    pool = futures.ProcessPoolExecutor(n, mp_context=ctx, initializer=_init_process, initargs=(shared,))
    try:
        pending = {pool.submit(_process_task, fn, i, job) for i, job in enumerate(jobs)}
        while pending:
            finished, pending = futures.wait(pending, timeout=0.5)
            for f in finished:
                i, result, mb = f.result()
                results[i] = result
                peak = max(peak, mb)
            done[:] = shared[:]
            progress()
    except BaseException:
        # A pool's shutdown waits for its workers, and a hung one never ends: stop them first.
        for worker in set(multiprocessing.active_children()) - before:
            worker.kill()
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()
    return results, {'backend': 'processes', 'workers': n, 'peak_worker_rss_mb': peak}


def _dask_task(fn: ChunkFn, index: int, args: Any) -> tuple[Any, float]:
    """Runs on a Dask worker: fn, with its progress logged as a worker event the client hears."""
    from distributed import get_worker

    worker = get_worker()

    def report(fraction: float) -> None:
        worker.log_event(PROGRESS_TOPIC, (index, fraction))

    return fn(args, report), _peak_rss_mb()


def _run_dask(
    fn: ChunkFn,
    jobs: Sequence[Any],
    workers: int | None,
    address: str | None,
    done: list[float],
    progress: Callable[[], None],
) -> tuple[list[Any], dict[str, Any]]:
    try:
        from distributed import Client
    except ImportError as e:
        raise BackendError(f'the dask backend needs dask.distributed ({e}); or use --backend processes') from None
    cluster = _local_cluster(fn, max(1, min(workers or os.cpu_count() or 1, len(jobs)))) if address is None else None
    try:
        # The connect timeout is the user's Dask config (distributed.comm.timeouts.connect, 30 s).
        client = Client(cluster if cluster is not None else address)
    except (OSError, TimeoutError) as e:
        if cluster is not None:
            cluster.close()
        raise BackendError(f'no Dask scheduler answers at {address}: {e}') from None
    try:
        client.subscribe_topic(PROGRESS_TOPIC, lambda event: _note(done, event))
        names = client.scheduler_info().get('workers', {})
        results, peak = _gather(client, fn, jobs, done, progress)
        return results, {'backend': 'dask', 'workers': len(names), 'peak_worker_rss_mb': peak}
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _local_cluster(fn: ChunkFn, n: int) -> Any:
    """A LocalCluster of n single-threaded worker processes, configured for numpy chunks."""
    import dask
    from distributed import LocalCluster

    # One single-threaded worker process per core: the chunks are numpy loops holding the GIL.
    # Without a dashboard nobody reads the workers' statistical profiler, which samples the
    # running chunk's stack every 10 ms under the GIL. Dask's nannies also start workers with
    # MALLOC_TRIM_THRESHOLD_=65536, so glibc hands freed memory back to the kernel at once
    # and takes it again for the next sample's arrays: half of the CPU time went to page
    # faults (1000 runs of 16 s: 17.6 s against 11.9 s on forked workers; docs/scaling.md).
    embedded = {
        'distributed.worker.profile.enabled': False,
        'distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_': None,
        # Forked from a forkserver, as the processes backend's workers (_worker_context).
        'distributed.worker.multiprocessing-method': 'forkserver',
        # Every worker's event loop ticks every 20 ms by default to notice that it is blocked;
        # each tick takes the GIL from the running chunk: 1000 runs of paper 001 took 26.4-28.8 s
        # with a 1 s tick against 29.4-30.5 s (docs/scaling.md). Blocked-loop warnings still come
        # at the tick limit (3 s).
        'distributed.admin.tick.interval': '1s',
    }
    _worker_context(fn)
    with dask.config.set(embedded):
        return LocalCluster(
            n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=logging.ERROR
        )


def _gather(
    client: Any, fn: ChunkFn, jobs: Sequence[Any], done: list[float], progress: Callable[[], None]
) -> tuple[list[Any], float]:
    """Every job's result in job order, and the largest worker memory any chunk reported (MB)."""
    from distributed import wait

    pending = [
        client.submit(_dask_task, fn, i, job, key=f'quad-chunk-{i}-{os.getpid()}-{id(jobs)}', pure=False)
        for i, job in enumerate(jobs)
    ]
    index = {f.key: i for i, f in enumerate(pending)}
    results: list[Any] = [None] * len(jobs)
    peak = 0.0
    remaining = set(pending)
    while remaining:
        with contextlib.suppress(TimeoutError):  # a timeout only refreshes the progress
            wait(list(remaining), timeout=0.5, return_when='FIRST_COMPLETED')
        for f in [f for f in remaining if f.done()]:
            remaining.discard(f)
            i = index[f.key]
            results[i], mb = f.result()
            peak = max(peak, mb)
            done[i] = 1.0
        progress()
    return results, peak


def _note(done: list[float], event: Any) -> None:
    _, (index, fraction) = event
    if done[index] < 1.0:
        done[index] = fraction
