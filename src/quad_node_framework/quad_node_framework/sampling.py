"""One sampling path per control loop, on either clock (docs/architecture.md, "Synchronous
simulated time").

Off sync a loop samples on a timer of its period (wall time, or /clock with use_sim_time); on
synchronous simulated time it samples on each odometry stamped at one of its instants and then
reports the instant done on sync/done, so that the plant advances only when every due loop has
had its say. Either way an instant is sampled once, and only when the loop is active, has its
inputs and every output has its readers (so no listener misses the start of a flight).
"""

from __future__ import annotations

from typing import Any


class SampledLoop:
    """A mixin of QuadNode for the two loops. A loop provides ``sample(t)``, ``outputs()`` and
    ``output_count()`` (what it has published in all) and may refine the hooks below."""

    # The loop's output is itself its report of an instant (the plant takes a command stamped t
    # as the commander's done at t), so an instant is reported only when nothing went out.
    done_by_output = False

    def start_sampling(self, period: float) -> bool:
        """Declare ``sync`` and set the loop's clock up (a timer off sync); the sync flag. The
        loop passes ``on_instant_odometry`` to subscribe_odometry when it is on sync."""
        self.sync = self.declare_sync(period)
        self.pending_t: float | None = None
        self.sample_timer = None if self.sync else self.create_timer(period, self.on_sample)
        return self.sync

    def inputs_ready(self) -> bool:
        """Whether the loop has what a sample needs (odometry, by default)."""
        return self.meas is not None

    def instant_complete(self, t: float) -> bool:
        """On sync: whether every input of instant t is here (a faster loop waits for the setpoint
        a slower loop sends at an instant they share)."""
        return True

    def watchdogs_pass(self, now: float) -> bool:
        """Off sync, before a sample: False holds it (an input went stale); on sync the plant waits
        for every input, so none can."""
        return True

    def on_sample(self) -> None:
        """The sampling timer (off sync)."""
        if not (self.active and self.inputs_ready() and self.outputs_matched(*self.outputs())):
            return
        now = self.clock_s()
        if self.new_instant(now, self.sample_timer) and self.watchdogs_pass(now):
            self.sample(now)

    def on_instant_odometry(self) -> None:
        """On sync: odometry stamped at one of this loop's instants makes that instant pending."""
        t = self.meas.t
        if self.is_instant(t, self.sync_period):
            self.pending_t = t
            self.try_instant()

    def try_instant(self) -> None:
        """On sync: sample the pending instant and report it, once its inputs and every reader of
        the outputs are here (called again when an input arrives or the reader wait ends)."""
        t = self.pending_t
        if t is None or not self.inputs_ready():
            return
        if not self.outputs_matched(*self.outputs()):
            self.sync_wait_timer.reset()  # look again shortly (a steady-clock timer)
            return
        if not self.instant_complete(t):
            return
        self.pending_t = None
        before = self.output_count()
        if self.new_instant(t):
            self.sample(t)
        if not (self.done_by_output and self.output_count() != before):
            self.sync_done(t, self.output_count())

    def on_sync_wait(self) -> None:
        self.try_instant()

    # Provided by the loop.
    def sample(self, now: float) -> None:
        raise NotImplementedError

    def outputs(self) -> list[Any]:
        raise NotImplementedError

    def output_count(self) -> int:
        raise NotImplementedError
