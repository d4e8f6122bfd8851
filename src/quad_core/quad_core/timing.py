"""How well a sampled loop kept its period: samples taken, instants missed, late samples and
the sampling jitter, in constant memory (docs/results.md: missed samples are measured, never
hidden).

A loop of period T that samples at t_k should see t_k - t_{k-1} = T. An interval of about n T
(n >= 2, rounded) means n - 1 instants were skipped; a sample that comes more than
LATE_FRACTION of a period after its instant, without skipping one, is late; the jitter is
|t_k - t_{k-1} - T|. Percentiles are over the newest WINDOW intervals,
so a long flight costs no more memory than a short one.
"""

from __future__ import annotations

from typing import Any

import numpy as np

WINDOW = 4096
LATE_FRACTION = 0.1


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
        self._jitter = np.zeros(WINDOW)
        self._count = 0

    def sample(self, t: float) -> None:
        """A sample was taken at time t (s, the loop's clock)."""
        self.samples += 1
        if self.last_t is not None:
            interval = t - self.last_t
            steps = max(1, int(round(interval / self.period)))
            self.skipped += steps - 1
            deviation = abs(interval - self.period)
            self.late += int(steps == 1 and interval - self.period > LATE_FRACTION * self.period)
            self._jitter[self._count % WINDOW] = deviation
            self._count += 1
        self.last_t = t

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
        }
