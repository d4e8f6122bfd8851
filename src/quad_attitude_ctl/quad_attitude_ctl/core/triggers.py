"""When the attitude loop transmits its command: periodic, or on an event with a heartbeat.

Every trigger keeps a minimum inter-event time (no Zeno behaviour: within it nothing is sent)
and a maximum silence (after it a heartbeat is sent even if the rule has not fired; real
autopilots fail safe after 0.25-0.5 s without commands). The first sample always sends.
Each decision records its reason, so trigger sends and heartbeats are counted apart.

Rules (DESIGN.md; ISSUE 2):
  periodic:     every sample.
  relative:     |u_i - u_held,i| >= delta |u_i| + m_i for some component i (relative threshold
                on the control, after Girard-style mixed thresholds).
  state_error:  ||x - x_held||^2 >= sigma0 + sigma1 ||e||^2, x = [eta, omega], e the attitude
                tracking error now.
  adaptive:     ||x - x_held||^2 >= sigma0 + sigma1 ||z(t_k)||^2 + sigma2 ||Theta(t_k)||^2, with
                the controller's tracking errors z and adaptive weights Theta as they were at the
                last send t_k (paper 003's adaptive trigger, eq. 62-63; substitute form of
                papers.md 4.4). Controllers without weights give the setpoint error and 0.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from quad_msgs_util.core.params import Registry, build, param
from quad_msgs_util.core.rotations import wrap_angle
from quad_msgs_util.core.state import Measurement

TRIGGERS = Registry('trigger')

NONE, EVENT, HEARTBEAT = 0, 1, 2
REASONS = {NONE: 'none', EVENT: 'trigger', HEARTBEAT: 'heartbeat'}


@dataclass
class TriggerParams:
    min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
    max_silence_s: float = param(0.3, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)


class Trigger:
    """Base: holds what was last sent and enforces the timing bounds; subclasses give fires()."""

    name: ClassVar[str] = ''
    description: ClassVar[str] = ''
    Params: ClassVar[type] = TriggerParams

    def __init__(self, params: TriggerParams, period: float, batch: int = 1) -> None:
        if not period > 0:
            raise ValueError(f'trigger period must be positive, got {period}')
        if params.max_silence_s and params.max_silence_s < params.min_inter_event_s:
            from quad_msgs_util.core.params import ParameterError
            raise ParameterError(f'{self.name}.max_silence_s ({params.max_silence_s}) is below '
                                 f'min_inter_event_s ({params.min_inter_event_s})')
        self.p = params
        self.period = period
        self.batch = batch
        self.reset()

    def reset(self) -> None:
        b = self.batch
        self.last_send = np.full(b, -np.inf)
        self.held_u = np.zeros((b, 4))
        self.held_x = np.zeros((b, 6))
        self.count = {'trigger': np.zeros(b, int), 'heartbeat': np.zeros(b, int)}

    def fires(self, u: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def decide(self, t: float, u: np.ndarray, meas: Measurement, setpoint: np.ndarray,
               terms: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """Reason per row (NONE, EVENT or HEARTBEAT) for sending u at time t; updates what is held.

        terms: the controller's ``trigger_terms()`` for this sample (used by ``adaptive``)."""
        x = np.concatenate([meas.euler, meas.omega], axis=1)
        error = wrap_angle(meas.euler - setpoint[:, 0:3])
        since = t - self.last_send
        # Half a sample of slack: loop times are multiples of the period up to rounding.
        eps = 0.5 * self.period
        first = ~np.isfinite(self.last_send)
        allowed = first | (since >= self.p.min_inter_event_s - eps)
        fired = first | self.fires(u, x, error)
        reason = np.where(allowed & fired, EVENT, NONE)
        if self.p.max_silence_s > 0:
            due = (reason == NONE) & (since >= self.p.max_silence_s - eps)
            reason = np.where(due, HEARTBEAT, reason)
        sent = reason != NONE
        self.last_send = np.where(sent, t, self.last_send)
        self.held_u = np.where(sent[:, None], u, self.held_u)
        self.held_x = np.where(sent[:, None], x, self.held_x)
        self.count['trigger'] += reason == EVENT
        self.count['heartbeat'] += reason == HEARTBEAT
        return reason


def make_trigger(name: str, values: dict | None = None, period: float = 0.01, batch: int = 1) -> Trigger:
    cls = TRIGGERS.get_class(name)
    return cls(build(cls.Params, values, prefix=f'{name}.'), period, batch)


@TRIGGERS.register
class Periodic(Trigger):
    name = 'periodic'
    description = 'send at every sample (time-triggered)'

    @dataclass
    class Params:
        min_inter_event_s: float = param(0.0, 'unused by periodic (every sample is sent)', 0.0, 0.0)
        max_silence_s: float = param(0.0, 'unused by periodic (every sample is sent)', 0.0, 0.0)

    def fires(self, u: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        return np.ones(self.batch, bool)

    def decide(self, t: float, u: np.ndarray, meas: Measurement, setpoint: np.ndarray,
               terms: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """Every sample is sent: the same bookkeeping as the base without evaluating a rule
        (a 1000-run Monte Carlo calls this 65,000 times)."""
        self.last_send = np.full(self.batch, t)
        self.held_u = u
        self.count['trigger'] += 1
        return np.full(self.batch, EVENT, np.int8)


@TRIGGERS.register
class RelativeThreshold(Trigger):
    name = 'relative'
    description = 'send when |u - u_held| >= delta |u| + margin in any component'

    @dataclass
    class Params(TriggerParams):
        delta: float = param(0.05, 'relative threshold on each command component', 0.0, 10.0)
        margin_thrust: float = param(0.1, 'absolute threshold on thrust (N)', 0.0, 1e4)
        margin_torque: float = param(0.005, 'absolute threshold on each torque (N m)', 0.0, 1e4)
        min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
        max_silence_s: float = param(0.3, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def fires(self, u: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        p = self.p
        margin = np.array([p.margin_thrust] + [p.margin_torque] * 3)
        return np.any(np.abs(u - self.held_u) >= p.delta * np.abs(u) + margin, axis=1)


@TRIGGERS.register
class StateErrorThreshold(Trigger):
    name = 'state_error'
    description = 'send when ||x - x_held||^2 >= sigma0 + sigma1 ||e||^2 (x = attitude and rates)'

    @dataclass
    class Params(TriggerParams):
        sigma0: float = param(5e-5, 'absolute threshold (rad^2, (rad/s)^2)', 0.0, 1e4)
        sigma1: float = param(0.0, 'relative threshold on the squared tracking error', 0.0, 1e4)
        min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
        max_silence_s: float = param(0.3, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def fires(self, u: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        gap = np.sum((x - self.held_x) ** 2, axis=1)
        return gap >= self.p.sigma0 + self.p.sigma1 * np.sum(error ** 2, axis=1)


@TRIGGERS.register
class AdaptiveStateError(Trigger):
    name = 'adaptive'
    description = ('send when ||x - x_held||^2 >= sigma0 + sigma1 ||z_held||^2 + sigma2 ||Theta_held||^2 '
                   '(paper 003)')

    @dataclass
    class Params(TriggerParams):
        sigma0: float = param(5e-5, 'absolute threshold (rad^2, (rad/s)^2)', 0.0, 1e4)
        sigma1: float = param(0.0, 'weight of the squared tracking errors at the last send', 0.0, 1e4)
        sigma2: float = param(0.0, 'weight of the squared adaptive weights at the last send', 0.0, 1e4)
        min_inter_event_s: float = param(0.0, 'shortest time between two sends (s); 0 = one sample', 0.0, 60.0)
        max_silence_s: float = param(0.5, 'longest time without a send before a heartbeat (s)', 0.0, 3600.0)

    def reset(self) -> None:
        super().reset()
        self.held_terms = {'error_sq': np.zeros(self.batch), 'weights_sq': np.zeros(self.batch)}

    def decide(self, t: float, u: np.ndarray, meas: Measurement, setpoint: np.ndarray,
               terms: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """As every trigger; then, on the rows that sent, hold this sample's terms (the rule
        compares against the terms of the last send)."""
        if terms is None:
            error = wrap_angle(meas.euler - setpoint[:, 0:3])
            terms = {'error_sq': np.sum(error ** 2, axis=1), 'weights_sq': np.zeros(self.batch)}
        reason = super().decide(t, u, meas, setpoint, terms)
        sent = reason != NONE
        for key, held in self.held_terms.items():
            self.held_terms[key] = np.where(sent, terms[key], held)
        return reason

    def fires(self, u: np.ndarray, x: np.ndarray, error: np.ndarray) -> np.ndarray:
        p, held = self.p, self.held_terms
        gap = np.sum((x - self.held_x) ** 2, axis=1)
        return gap >= p.sigma0 + p.sigma1 * held['error_sq'] + p.sigma2 * held['weights_sq']
