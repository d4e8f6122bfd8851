"""Every registered inner controller and trigger through its interface, and the one inner-loop
step (docs/architecture.md: one interface per kind of part, a contract test runs every part)."""

import numpy as np
import pytest

from quad_attitude_ctl.core.base import InnerController, inner_registry, make_inner
from quad_attitude_ctl.core.inner_loop import InnerLoop
from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, NONE, TRIGGERS, make_trigger
from quad_core.params import ParameterError
from quad_core.testing import hover_measurement, perturbed_measurement, retune_problems, schema_problems
from quad_core.vehicles import PAPER002

INNER = sorted(inner_registry())


def test_registry_holds_the_paper_002_and_baseline_controllers():
    for name in ('pd', 'rct002', 'rct002_nominal', 'hinf001', 'rise000', 'aetfc003'):
        assert name in INNER


@pytest.mark.parametrize('name', INNER)
def test_inner_controller_gives_zero_torque_at_zero_error(name):
    ctl = make_inner(name, PAPER002, period=0.01, batch=2)
    meas = hover_measurement(2)
    sp = np.tile([0.0, 0.0, 0.0, PAPER002.hover_thrust], (2, 1))
    ctl.reset(meas, sp)
    for _ in range(5):
        u = ctl.update(meas, sp)
        ctl.applied(u, np.ones(2, bool))
    assert u.shape == (2, 4)
    assert np.allclose(u[:, 0], PAPER002.hover_thrust)
    assert np.allclose(u[:, 1:], 0.0, atol=1e-12)


@pytest.mark.parametrize('name', INNER)
def test_inner_controller_pushes_toward_the_setpoint(name):
    ctl = make_inner(name, PAPER002, period=0.01, batch=1)
    meas = hover_measurement(1)
    sp = np.array([[0.1, -0.1, 0.2, PAPER002.hover_thrust]])
    ctl.reset(meas, np.array([[0.0, 0.0, 0.0, PAPER002.hover_thrust]]))
    u = ctl.update(meas, sp)
    assert np.all(np.isfinite(u))
    assert u[0, 1] > 0 and u[0, 2] < 0 and u[0, 3] > 0


class ScriptedInner(InnerController):
    """Returns whatever the test sets as next_command; records what it was told is applied."""

    def update(self, meas, setpoint):
        return self.next_command

    def applied(self, command, sent):
        self.applied_to = command.copy()


@pytest.mark.parametrize('name', sorted(TRIGGERS))
def test_trigger_interface(name):
    controller = ScriptedInner(PAPER002, None, 0.01, batch=2)
    loop = InnerLoop(controller, make_trigger(name, period=0.01, batch=2))
    meas = hover_measurement(2)
    sp = np.tile([0.0, 0.0, 0.0, 15.0], (2, 1))
    loop.reset(meas, sp)
    rng = np.random.default_rng(1)
    reasons, lowest, highest = [], np.full((2, 4), np.inf), np.full((2, 4), -np.inf)
    for k in range(200):
        u = np.tile([15.0, 0.0, 0.0, 0.0], (2, 1)) + rng.normal(0, [0.3, 0.01, 0.01, 0.01], (2, 4))
        controller.next_command = u
        lowest, highest = np.minimum(lowest, u), np.maximum(highest, u)
        before = loop.held.copy()
        r = loop.step(k * 0.01, meas, sp)
        assert r.shape == (2,) and set(r.tolist()) <= {NONE, EVENT, HEARTBEAT}
        # What a trigger transmits is the command or a smoothing of the commands so far.
        assert np.all((loop.command >= lowest - 1e-12) & (loop.command <= highest + 1e-12))
        assert np.array_equal(loop.held[r != 0], loop.command[r != 0])
        assert np.array_equal(loop.held[r == 0], before[r == 0])  # the hold keeps the last send
        assert np.array_equal(controller.applied_to, loop.held)
        reasons.append(r)
    reasons = np.array(reasons)
    assert np.all(reasons[0] == EVENT)  # the first sample always sends
    counts = loop.counts
    assert np.array_equal(counts['sent'], np.sum(reasons != NONE, axis=0))
    assert np.array_equal(counts['heartbeats'], np.sum(reasons == HEARTBEAT, axis=0))
    assert np.all(counts['samples'] == 200)
    if name == 'periodic':
        assert np.all(reasons == EVENT)


@pytest.mark.parametrize('kind,registry', [('inner', inner_registry()), ('trigger', TRIGGERS)])
def test_every_parameter_is_described_and_bounded_gains_refuse_negatives(kind, registry):
    problems = [line for name, part in registry.items() for line in schema_problems(f'{kind} {name}', part)]
    assert not problems, '\n'.join(problems)


def test_unknown_names_fail_with_the_known_ones():
    with pytest.raises(ParameterError, match=r'known: .*rct002'):
        make_inner('nope', PAPER002)
    with pytest.raises(ParameterError, match='known'):
        make_trigger('nope')


@pytest.mark.parametrize('name', sorted(n for n in TRIGGERS if n != 'periodic'))
def test_event_triggers_stay_quiet_on_a_steady_loop_and_fire_on_a_jump(name):
    """Nothing changes: after the first send only heartbeats, one per maximum silence. Command and
    state jump far beyond any default threshold: the rule fires at that very sample."""
    controller = ScriptedInner(PAPER002, None, 0.01, batch=1)
    loop = InnerLoop(controller, make_trigger(name, period=0.01, batch=1))
    meas = hover_measurement(1)
    sp = np.array([[0.0, 0.0, 0.0, 15.0]])
    loop.reset(meas, sp)
    controller.next_command = np.array([[15.0, 0.0, 0.0, 0.0]])
    reasons = [loop.step(k * 0.01, meas, sp)[0] for k in range(100)]
    silence = loop.trigger.p.max_silence_s
    assert reasons[0] == EVENT and EVENT not in reasons[1:]
    assert reasons.count(HEARTBEAT) == (int(0.99 / silence + 1e-9) if silence else 0)
    controller.next_command = np.array([[25.0, 1.0, -1.0, 0.5]])
    moved = hover_measurement(1)
    moved.omega = np.array([[2.0, -2.0, 1.0]])
    assert loop.step(1.0, moved, sp)[0] == EVENT


def _drive_inner(ctl, n):
    """n samples on inputs fixed by the sample index (so two controllers see the same ones)."""
    out = []
    for _ in range(n):
        k = getattr(ctl, 'test_step', 0)
        ctl.test_step = k + 1
        meas = perturbed_measurement(2, seed=k)
        sp = np.array([[0.1 * np.sin(0.3 * k), -0.05, 0.2, PAPER002.hover_thrust * (1 + 0.05 * np.cos(k))]] * 2)
        u = ctl.update(meas, sp)
        ctl.applied(u, np.array([True, k % 3 == 0]))
        out.append(u.copy())
    return out


@pytest.mark.parametrize('name', INNER)
def test_inner_controller_takes_every_live_parameter(name):
    """ros2 param set on a running node calls retune(): every field that acts on a fresh
    controller must act on a running one, and retuning to the same values changes nothing."""
    cls = inner_registry().get_class(name)

    def make(params):
        ctl = cls(PAPER002, params, 0.01, batch=2)
        ctl.reset(perturbed_measurement(2, seed=99), np.array([[0.0, 0.0, 0.0, PAPER002.hover_thrust]] * 2))
        return ctl

    params = make_inner(name, PAPER002).p
    assert retune_problems(make, params, _drive_inner) == []


@pytest.mark.parametrize('name', sorted(n for n in TRIGGERS if n != 'periodic'))
def test_trigger_retune_refuses_a_heartbeat_shorter_than_the_floor_and_keeps_the_old_thresholds(name):
    import dataclasses

    trigger = make_trigger(name, period=0.01)
    old = trigger.p
    bad = dataclasses.replace(old, min_inter_event_s=0.5, max_silence_s=0.2)
    with pytest.raises(ParameterError, match='max_silence_s'):
        trigger.retune(bad)
    assert trigger.p is old
    good = dataclasses.replace(old, max_silence_s=1.0)
    trigger.retune(good)
    assert trigger.p is good
