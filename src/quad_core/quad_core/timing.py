"""How well a sampled loop kept its period: samples taken, instants missed, late samples and
the sampling jitter, in constant memory (docs/results.md: missed samples are measured, never
hidden).

A loop of period T that samples at t_k should see t_k - t_{k-1} = T; the jitter is
|t_k - t_{k-1} - T|. Where the loop's timer keeps a grid of instants (an rcl timer does: it
moves its next call by whole periods, past any it skipped), a sample belongs to the latest
instant at or before it; the instants from the first sample's to the latest one's, less the
samples taken, were missed. A sample more than LATE_ON_GRID of a period after its instant is
late, as is one that came after the next instant and was caught up (the executor's dispatch
alone puts every sample of a 1 kHz loop a few tenths of a period after its instant; the jitter
shows that). Without a grid the intervals say it: an interval of about n T (n >= 2, rounded)
counts n - 1 skipped, which also takes a sample more than half a period late for a skip, and
one more than LATE_FRACTION of a period after the last is late. Percentiles are over the
newest WINDOW intervals, so a long flight costs no more memory than a short one.
"""

from __future__ import annotations

from typing import Any

import numpy as np

WINDOW = 4096
LATE_FRACTION = 0.1
LATE_ON_GRID = 0.5  # what the intervals would have taken for a skip


class LoopTiming:
    """Sampling statistics of one loop with nominal period T (s)."""

    def __init__(self, period: float) -> None:
        if not period > 0:
            raise ValueError(f'loop period must be positive, got {period}')
        self.period = period
        self.samples = 0
        self.skipped = 0
        self.late = 0
        self.last_t: float | None = None
        self.grid_at: float | None = None  # one instant of the timer's grid
        self.first_instant: int | None = None
        self.last_instant = 0
        self._jitter = np.zeros(WINDOW)
        self._count = 0
        self.max_interval: float | None = None  # the longest time between two samples (s)

    def set_grid(self, instant: float) -> None:
        """The sampling timer's instants are instant + k T (its next call, say)."""
        self.grid_at = instant

    def sample(self, t: float) -> None:
        """A sample was taken at time t (s, the loop's clock)."""
        self.samples += 1
        if self.grid_at is not None:
            self._on_grid(t)
        if self.last_t is not None:
            interval = t - self.last_t
            if self.grid_at is None:
                steps = max(1, int(round(interval / self.period)))
                self.skipped += steps - 1
                self.late += int(steps == 1 and interval - self.period > LATE_FRACTION * self.period)
            self._jitter[self._count % WINDOW] = abs(interval - self.period)
            self._count += 1
            self.max_interval = interval if self.max_interval is None else max(self.max_interval, interval)
        self.last_t = t

    def _on_grid(self, t: float) -> None:
        """Missed and late against the timer's grid (a microsecond of slack for rounding)."""
        k = int(np.floor((t - self.grid_at) / self.period + 1e-6 / self.period))
        if self.first_instant is None:
            self.first_instant = self.last_instant = k - 1
        caught_up = k <= self.last_instant  # the sample before this one was a period or more late
        self.last_instant = max(k, self.last_instant)
        self.late += int(caught_up or t - (self.grid_at + k * self.period) > LATE_ON_GRID * self.period)
        self.skipped = max(0, self.last_instant - self.first_instant - self.samples)

    def resume(self, t: float) -> None:
        """Sampling resumes at t after a pause (a managed node held inactive): the instants of the
        pause are neither missed nor an interval."""
        self.last_t = None
        if self.grid_at is None or self.first_instant is None:
            return
        next_instant = int(np.ceil((t - self.grid_at) / self.period - 1e-6 / self.period))
        gap = max(0, next_instant - 1 - self.last_instant)
        self.first_instant += gap
        self.last_instant += gap

    @property
    def missed_share(self) -> float:
        """Skipped instants as a share of the instants the loop should have sampled."""
        due = self.samples + self.skipped
        return self.skipped / due if due else 0.0

    def jitter_percentiles(self) -> tuple[float | None, float | None]:
        """(p50, p99) of |interval - period| over the newest WINDOW intervals (s)."""
        n = min(self._count, WINDOW)
        if n == 0:
            return None, None
        p50, p99 = np.percentile(self._jitter[:n], [50, 99])
        return float(p50), float(p99)

    def report(self) -> dict[str, Any]:
        p50, p99 = self.jitter_percentiles()
        return {
            'samples': self.samples,
            'missed': self.skipped,
            'late': self.late,
            'missed_share': self.missed_share,
            'jitter_p50_s': p50,
            'jitter_p99_s': p99,
            'max_interval_s': self.max_interval,
        }


class DurationHistogram:
    """Percentiles of a flight's durations (latencies, gaps) in constant memory: log-spaced bins
    of relative width RESOLUTION between LOW_S and HIGH_S, a percentile read back to within
    that width (docs/reliability.md, soak). Durations below LOW_S (including negative ones, a
    clock offset between machines) count in the lowest bin, above HIGH_S in the highest; the
    exact minimum and maximum are kept."""

    LOW_S = 1e-7
    HIGH_S = 1e3
    RESOLUTION = 0.01

    def __init__(self) -> None:
        self._log_low = np.log(self.LOW_S)
        self._log_step = np.log1p(self.RESOLUTION)
        self._counts = np.zeros(int(np.ceil(np.log(self.HIGH_S / self.LOW_S) / self._log_step)) + 1, dtype=np.int64)
        self.count = 0
        self.total = 0.0
        self.minimum = float('inf')
        self.maximum = float('-inf')

    def add(self, duration_s: float) -> None:
        if not np.isfinite(duration_s):
            return
        self.count += 1
        self.total += duration_s
        self.minimum = min(self.minimum, duration_s)
        self.maximum = max(self.maximum, duration_s)
        position = (np.log(duration_s) - self._log_low) / self._log_step if duration_s > self.LOW_S else 0.0
        self._counts[min(int(position), len(self._counts) - 1)] += 1

    @property
    def mean(self) -> float | None:
        return self.total / self.count if self.count else None

    def percentile(self, q: float) -> float | None:
        """The q-th percentile (0..100): the geometric centre of the bin that holds it, clipped
        to the exact extremes (the extreme itself in an out-of-range bin); None before the first
        duration."""
        if self.count == 0:
            return None
        rank = q / 100.0 * (self.count - 1)
        k = int(np.searchsorted(np.cumsum(self._counts), rank, side='right'))
        if k == 0 and self.minimum < self.LOW_S:
            return self.minimum  # the lowest bin holds everything below its range
        if k == len(self._counts) - 1 and self.maximum > self.HIGH_S:
            return self.maximum
        centre = float(np.exp(self._log_low + (k + 0.5) * self._log_step))
        return min(max(centre, self.minimum), self.maximum)
