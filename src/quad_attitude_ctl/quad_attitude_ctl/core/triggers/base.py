"""The trigger interface: when the attitude loop transmits its command (docs/triggers.md).

A trigger decides, and may smooth the command it judges and transmits (``transmitted``); the
inner loop (inner_loop.py) owns the command the actuator holds and the transmission counters.
Every trigger keeps a minimum inter-event time (no Zeno behaviour: within it nothing is sent)
and a maximum silence (after it a heartbeat is sent even if the rule has not fired; real
autopilots fail safe after 0.25-0.5 s without commands). The first sample always sends. Each
decision is a reason per row, so rule sends and heartbeats are counted apart. One file per rule
in this folder; every file is imported on first use of TRIGGERS.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from quad_core.compiled import kernel
from quad_core.params import ParameterError, Registry, build, param
from quad_core.rotations import wrap_angle
from quad_core.state import Measurement

TRIGGERS = Registry(
    'trigger',
    plugins='quad_attitude_ctl.core.triggers',
    entry_group='quad_cascade.triggers',
)

NONE, EVENT, HEARTBEAT = 0, 1, 2


@dataclass
class TriggerParams:
    min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
    max_silence_s: float = param(0.3, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def check(self, prefix: str = '') -> None:
        """A heartbeat cannot be due before the next send is allowed."""
        if self.max_silence_s and self.max_silence_s < self.min_inter_event_s:
            raise ParameterError(
                f'{prefix}max_silence_s ({self.max_silence_s}) is below min_inter_event_s ({self.min_inter_event_s})'
            )


class Trigger:
    """Base: remembers when it last sent and the state then, and enforces the timing bounds;
    subclasses give fires()."""

    name: ClassVar[str] = ''
    description: ClassVar[str] = ''
    Params: ClassVar[type] = TriggerParams

    def __init__(self, params: TriggerParams, period: float, batch: int = 1) -> None:
        if not period > 0:
            raise ValueError(f'trigger period must be positive, got {period}')
        params.check(f'{self.name}.')
        self.p = params
        self.period = period
        self.batch = batch
        self.reset()

    def retune(self, params: TriggerParams) -> None:
        """New thresholds (same schema) from the next decision on; when it last sent is kept."""
        params.check(f'{self.name}.')
        self.p = params

    def reset(self) -> None:
        b = self.batch
        self.last_send = np.full(b, -np.inf)
        self.held_x = np.zeros((b, 6))

    def transmitted(self, u: np.ndarray) -> np.ndarray:
        """The command this trigger judges and, when it sends, transmits, from the controller's
        u of this sample: u itself here; a rule may smooth it first (``lowpass``). Called once per
        sample, before decide()."""
        return u

    def fires(self, u: np.ndarray, held: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        """Per row: the rule asks to send u (held: the command the actuator holds)."""
        raise NotImplementedError

    def decide(
        self,
        t: float,
        u: np.ndarray,
        held: np.ndarray,
        meas: Measurement,
        setpoint: np.ndarray,
        terms: dict[str, np.ndarray] | None = None,
    ) -> np.ndarray:
        """Reason per row (NONE, EVENT or HEARTBEAT) for sending u at time t.

        held: the command the actuator holds now (the last one sent); terms: the controller's
        ``trigger_terms()`` for this sample (used by ``adaptive``)."""
        x = np.concatenate([meas.euler, meas.omega], axis=1)
        error = wrap_angle(meas.euler - setpoint[:, 0:3])
        fired = np.asarray(self.fires(u, held, x, error), bool)
        reason = np.empty(len(fired), np.int64)
        last_send = self.last_send.copy()  # a new array per decision, as before: no caller sees it move
        # Half a sample of slack: loop times are multiples of the period up to rounding.
        slack = 0.5 * self.period
        send_reasons(t, last_send, fired, self.p.min_inter_event_s, self.p.max_silence_s, slack, reason)
        self.last_send = last_send
        self.held_x = np.where((reason != NONE)[:, None], x, self.held_x)
        return reason


@kernel(signature='void(f8, f8[:], b1[:], f8, f8, f8, i8[:])')
def send_reasons(
    t: float,
    last_send: np.ndarray,
    fired: np.ndarray,
    min_gap: float,
    max_silence: float,
    eps: float,
    reason: np.ndarray,
) -> None:
    """The timing bounds of the module docstring per row, into reason: the first sample sends;
    a rule that fired sends once min_gap has passed since the last send (EVENT); with nothing
    sent for max_silence (> 0), a HEARTBEAT. last_send is moved to t where a row sends."""
    for i in range(len(last_send)):
        since = t - last_send[i]
        first = not np.isfinite(last_send[i])
        r = NONE
        if first or (fired[i] and since >= min_gap - eps):
            r = EVENT
        elif max_silence > 0 and since >= max_silence - eps:
            r = HEARTBEAT
        reason[i] = r
        if r != NONE:
            last_send[i] = t


def command_band(margin_thrust: float, margin_torque: float) -> np.ndarray:
    """The absolute threshold per command component: thrust, then the three torques."""
    return np.array([margin_thrust, margin_torque, margin_torque, margin_torque])


def make_trigger(name: str, values: dict | None = None, period: float = 0.01, batch: int = 1) -> Trigger:
    cls = TRIGGERS.get_class(name)
    return cls(build(cls.Params, values, prefix=f'{name}.'), period, batch)
