"""A progress bar on stderr for long commands (runs done, rate, time left), and nothing when
stderr is not a terminal or the output is JSON."""

from __future__ import annotations

import sys
from types import TracebackType

from tqdm import tqdm


class RunsProgress:
    """Work measured in units: a Monte Carlo's runs, a sweep's points, a flight's seconds."""

    def __init__(self, total: float, unit: str, label: str, enabled: bool | None = None) -> None:
        """unit: what total counts, plural ('runs', 'points', 's')."""
        show = sys.stderr.isatty() if enabled is None else enabled
        self.total = total
        self.bar = tqdm(
            total=total,
            unit=unit,
            desc=label,
            file=sys.stderr,
            disable=not show,
            dynamic_ncols=True,
            smoothing=0.2,
            bar_format='{desc}: {percentage:3.0f}%|{bar}| {n:.0f}/{total:.0f} {unit} '
            '[{elapsed}<{remaining}, {rate_fmt}]',
        )

    def fraction(self, done: float) -> None:
        """The share of the work done so far (0 to 1)."""
        self.bar.n = min(done, 1.0) * self.total
        self.bar.refresh()

    def __enter__(self) -> RunsProgress:
        return self

    def __exit__(self, kind: type | None, value: BaseException | None, tb: TracebackType | None) -> None:
        self.bar.close()
