"""Synchronous simulated time: the plant as the clock authority (docs/architecture.md).

The plant holds physics at an instant until every loop due there has finished its sample, then
integrates to the next instant any loop is due. Loops are due at the multiples of their period,
in whole physics steps, so the schedule is the headless lockstep's. A loop reports "done at t,
having published n messages"; the instant is complete when each due loop reported done at t
and every message the plant must hear (its commands) has arrived. A command stamped t is its
commander's done at t: the commander reports done only at the instants where it sent nothing.
"""

from __future__ import annotations

import numpy as np


class SyncSchedule:
    """Which loops are due at the current physics step, and what completes the instant.

    loops: name -> rate (Hz); commander: the loop whose published count the plant must have
    received before it moves on (the attitude loop: its commands change the held input)."""

    def __init__(self, loops: dict[str, float], dt: float, commander: str | None = None) -> None:
        if not loops:
            raise ValueError('synchronous time needs at least one loop to wait for')
        self.dt = dt
        self.steps = {}
        for name, rate in loops.items():
            n = round(1.0 / (rate * dt))
            if n < 1 or abs(n * dt * rate - 1.0) > 1e-6:
                raise ValueError(f'loop {name} at {rate:g} Hz is not a whole number of physics steps of {dt:g} s')
            self.steps[name] = n
        self.commander = commander
        self.k = 0
        self.done_t: dict[str, float] = {}
        self.published: dict[str, int] = {}

    @property
    def t(self) -> float:
        return self.k * self.dt

    def due(self) -> list[str]:
        """The loops that sample at the current instant."""
        return [name for name, n in self.steps.items() if self.k % n == 0]

    def done(self, t: float, loop: str, published: int) -> None:
        """A loop finished instant t with `published` messages sent in all."""
        self.done_t[loop] = max(t, self.done_t.get(loop, -1.0))
        self.published[loop] = published

    def command_arrived(self, t: float, received: int) -> None:
        """The commander's command stamped t arrived, the received-th: it sends nothing more at
        t, so this is its done (one sync/done message fewer per instant that sends)."""
        if self.commander is not None:
            self.done(t, self.commander, received)

    def complete(self, received: int) -> bool:
        """Every due loop finished the current instant, and `received` commands have arrived of
        those the commander published."""
        t = self.t
        for loop in self.due():
            if self.done_t.get(loop, -1.0) < t - 0.5 * self.dt:
                return False
        return self.commander is None or received >= self.published.get(self.commander, 0)

    def advance(self) -> int:
        """Move to the next instant any loop is due; the physics steps to integrate."""
        nxt = min((self.k // n + 1) * n for n in self.steps.values())
        n, self.k = nxt - self.k, nxt
        return n


class SyncDigest:
    """Sums over a synchronous flight that a headless run of the same scenario reproduces to float
    rounding: the instants, the true positions at them, and every command received (its stamp
    and values). Constant memory, so any flight length can be compared."""

    def __init__(self) -> None:
        self.instants = 0
        self.position_sum = np.zeros(3)
        self.commands = 0
        self.stamp_sum = 0.0
        self.command_sum = np.zeros(4)

    def instant(self, position: np.ndarray) -> None:
        self.instants += 1
        self.position_sum += position

    def command(self, stamp: float, u: np.ndarray) -> None:
        self.commands += 1
        self.stamp_sum += stamp
        self.command_sum += u

    def report(self) -> dict:
        return {
            'instants': self.instants,
            'position_sum': [float(v) for v in self.position_sum],
            'commands': self.commands,
            'stamp_sum': self.stamp_sum,
            'command_sum': [float(v) for v in self.command_sum],
        }
