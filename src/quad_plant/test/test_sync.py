"""The synchronous-time schedule: which loops are due, what completes an instant, where next."""

import numpy as np
import pytest

from quad_plant.core.sync import SyncDigest, SyncSchedule


def test_instants_are_the_lockstep_schedule():
    s = SyncSchedule({'outer': 50.0, 'inner': 100.0}, 0.001)
    seen = []
    for _ in range(6):
        seen.append((round(s.t, 9), sorted(s.due())))
        s.advance()
    assert seen == [(0.0, ['inner', 'outer']), (0.01, ['inner']), (0.02, ['inner', 'outer']),
                    (0.03, ['inner']), (0.04, ['inner', 'outer']), (0.05, ['inner'])]  # fmt: skip


def test_an_instant_completes_when_every_due_loop_is_done_and_its_commands_arrived():
    s = SyncSchedule({'outer': 50.0, 'inner': 100.0}, 0.001, commander='inner')
    assert not s.complete(received=0)
    s.done(0.0, 'inner', 1)
    assert not s.complete(received=1)  # the outer loop is due too
    s.done(0.0, 'outer', 1)
    assert not s.complete(received=0)  # the inner loop said it sent one command
    assert s.complete(received=1)
    assert s.advance() == 10
    assert not s.complete(received=1)  # done at 0 does not complete 0.01
    s.done(0.01, 'inner', 1)  # nothing sent at 0.01: the count stays
    assert s.complete(received=1)


def test_a_command_is_its_commanders_done():
    s = SyncSchedule({'outer': 50.0, 'inner': 100.0}, 0.001, commander='inner')
    s.done(0.0, 'outer', 1)
    s.command_arrived(0.0, received=1)  # the inner loop sent at 0 and reports no done there
    assert s.complete(received=1)
    s.advance()
    s.command_arrived(0.0, received=1)  # a command of an earlier instant completes nothing later
    assert not s.complete(received=1)
    s.command_arrived(0.01, received=2)
    assert s.complete(received=2)
    s.done(0.01, 'inner', 3)  # it said three: the third has not arrived
    assert not s.complete(received=2)


def test_a_rate_that_is_not_whole_physics_steps_is_refused():
    with pytest.raises(ValueError, match='not a whole number of physics steps'):
        SyncSchedule({'inner': 300.0}, 0.001)
    with pytest.raises(ValueError, match='at least one loop'):
        SyncSchedule({}, 0.001)


def test_digest_sums():
    d = SyncDigest()
    d.instant(np.array([1.0, 2.0, 3.0]))
    d.instant(np.array([1.0, 0.0, -1.0]))
    d.command(0.5, np.array([10.0, 0.1, 0.2, 0.3]))
    r = d.report()
    assert r['instants'] == 2 and r['position_sum'] == [2.0, 2.0, 2.0]
    assert r['commands'] == 1 and r['stamp_sum'] == 0.5 and r['command_sum'] == [10.0, 0.1, 0.2, 0.3]
