"""One inner-loop sample, the same everywhere it runs: the attitude node, the headless lockstep
(and so the Monte Carlo) and the replay of a bag (docs/architecture.md, "One sample").

    sp     = envelope.clamp(setpoint)                   roll, pitch, thrust within the vehicle's
    u      = controller.update(meas, sp)                every sample, sent or not
    u      = trigger.transmitted(u)                     u, or a smoothed u (lowpass)
    reason = trigger.decide(t, u, held, ...)            NONE, EVENT or HEARTBEAT per row
    held   = u where reason != NONE                     the zero-order hold of the actuator
    controller.applied(held, sent)                      what the plant really holds

The loop owns the hold and the transmission counters; the trigger decides (and may smooth).
"""

from __future__ import annotations

import numpy as np

from quad_core.state import Measurement

from .base import InnerController
from .envelope import Envelope, EnvelopeParams
from .triggers import EVENT, HEARTBEAT, NONE, Trigger

COUNTERS = ('samples', 'sent', 'events', 'heartbeats', 'clamped')


class InnerLoop:
    """An inner controller and its trigger, for a batch of B vehicles (rows)."""

    def __init__(self, controller: InnerController, trigger: Trigger, envelope: EnvelopeParams | None = None) -> None:
        if controller.batch != trigger.batch:
            raise ValueError(f'controller batch {controller.batch} != trigger batch {trigger.batch}')
        self.controller = controller
        self.trigger = trigger
        self.envelope = Envelope(controller.vehicle, envelope)
        self.batch = controller.batch
        self.held = np.zeros((self.batch, 4))
        self.command = np.zeros((self.batch, 4))
        self.counts = {k: np.zeros(self.batch, int) for k in COUNTERS}

    def reset(self, meas: Measurement, setpoint: np.ndarray) -> None:
        """Start the controller from meas and setpoint (B, 4); nothing is held or counted yet."""
        self.controller.reset(meas, self.envelope.clamp(setpoint)[0])
        self.trigger.reset()
        self.held = np.zeros((self.batch, 4))
        self.counts = {k: np.zeros(self.batch, int) for k in COUNTERS}

    def restart(self, meas: Measurement, setpoint: np.ndarray) -> None:
        """Re-initialise controller and trigger from meas and setpoint (after a failsafe), keeping
        the counters and what the actuator holds."""
        self.controller.reset(meas, self.envelope.clamp(setpoint)[0])
        self.trigger.reset()

    def step(self, t: float, meas: Measurement, setpoint: np.ndarray) -> np.ndarray:
        """One sample at loop time t: the reason per row; ``command`` is then what the trigger
        judged (the controller's command, or the trigger's smoothing of it) and ``held`` what the
        actuator holds (on rows that sent, ``command``)."""
        setpoint, clamped = self.envelope.clamp(setpoint)
        u = self.trigger.transmitted(self.controller.update(meas, setpoint))
        self.command = u
        reason = self.trigger.decide(t, u, self.held, meas, setpoint, self.controller.trigger_terms())
        sent = reason != NONE
        self.held = np.where(sent[:, None], u, self.held)
        self.controller.applied(self.held, sent)
        c = self.counts
        c['samples'] += 1
        c['sent'] += sent
        c['events'] += reason == EVENT
        c['heartbeats'] += reason == HEARTBEAT
        c['clamped'] += clamped
        return reason

    def counters(self, row: int = 0) -> dict[str, int]:
        """samples, sent, events, heartbeats and clamped setpoints of one row, as plain ints."""
        return {k: int(v[row]) for k, v in self.counts.items()}
