"""One inner-loop step everywhere (docs/architecture.md): the sequence of measurements and
setpoints the headless lockstep feeds its inner loop, run again through a node-free InnerLoop and
through the attitude node itself, gives the same sends and the same commands."""

import json
import pickle
import subprocess
import sys

import numpy as np
import pytest

from quad_attitude_ctl.core.base import make_inner
from quad_attitude_ctl.core.inner_loop import InnerLoop
from quad_attitude_ctl.core.triggers import NONE, make_trigger
from quad_core.vehicles import get_vehicle
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import get_scenario
from quad_lab.node_params import node_parameters
from quad_runner.graph import domain_lease, graph_env

DURATION_S = 4.0


@pytest.fixture(scope='module')
def recorded():
    """Every reset and step of the lockstep's inner loop in the demo, event mode."""
    calls = {'reset': None, 'steps': []}
    original_reset, original_step = InnerLoop.reset, InnerLoop.step

    def reset(self, meas, setpoint):
        calls['reset'] = (meas, setpoint.copy())
        return original_reset(self, meas, setpoint)

    def step(self, t, meas, setpoint):
        reason = original_step(self, t, meas, setpoint)
        calls['steps'].append((t, meas, setpoint.copy(), reason.copy(), self.held.copy()))
        return reason

    s = get_scenario('demo')
    mp = pytest.MonkeyPatch()
    mp.setattr(InnerLoop, 'reset', reset)
    mp.setattr(InnerLoop, 'step', step)
    try:
        result = simulate(s, 'event', duration_s=DURATION_S)
    finally:
        mp.undo()
    sends = int(np.sum(result.reason[:, 0] != NONE))
    assert 0.05 * len(calls['steps']) < sends < 0.5 * len(calls['steps'])  # an event flight, not periodic
    return s, calls


def test_node_free_loop_sends_what_the_lockstep_sent(recorded):
    s, calls = recorded
    trigger, values = s.trigger_for('event')
    period = 1.0 / s.inner_rate_hz
    loop = InnerLoop(
        make_inner(s.inner, get_vehicle(s.vehicle), s.inner_params, period), make_trigger(trigger, values, period)
    )
    loop.reset(*calls['reset'])
    for t, meas, sp, reason, held in calls['steps']:
        assert np.array_equal(loop.step(t, meas, sp), reason)
        assert np.array_equal(loop.held, held)
    assert loop.counters()['sent'] == sum(int(r[0] != NONE) for _, _, _, r, _ in calls['steps'])


NODE_SCRIPT = r"""
import json, pickle, sys
import rclpy
from quad_attitude_ctl.attitude_node import AttitudeNode
from quad_msgs_util import interfaces

params, path, t0 = json.loads(sys.argv[1]), sys.argv[2], 1000.0
with open(path, 'rb') as fh:
    calls = pickle.load(fh)
params['wait_readers'] = 0  # nothing listens here: publish() is replaced below
args = ['--ros-args'] + [a for k, v in params.items() for a in ('-p', f'{k}:={json.dumps(v)}')]
rclpy.init(args=args)
node = AttitudeNode()
now = {'t': 0.0}
class Clock:
    def now(self):
        return rclpy.time.Time(nanoseconds=int(round(now['t'] * 1e9)))
node.get_clock = lambda: Clock()
sent = []
command_of = lambda raw: list(interfaces.wrench_from_values(interfaces.wrench_fields(raw)[2])[0])
node.control_pub.publish = lambda raw: sent.append(command_of(raw))
out = []
for t, meas, sp, _reason, _held in calls['steps']:
    now['t'] = t0 + t
    node.meas, node.setpoint = meas, sp
    node.odom_rx = node.setpoint_rx = now['t']  # both just arrived: no failsafe engages
    before = len(sent)
    node.on_sample()
    out.append(sent[-1] if len(sent) > before else None)
print(json.dumps({'sends': out, 'counters': node.all_counters()}))
node.destroy_node()
rclpy.shutdown()
"""


@pytest.mark.graph
def test_attitude_node_sends_what_the_lockstep_sent(recorded, tmp_path):
    s, calls = recorded
    path = tmp_path / 'calls.pkl'
    path.write_bytes(pickle.dumps(calls))
    params = node_parameters(s, 'event')['attitude_controller']
    with domain_lease() as domain:
        out = subprocess.run(
            [sys.executable, '-c', NODE_SCRIPT, json.dumps(params), str(path)],
            capture_output=True,
            text=True,
            timeout=120,
            env=graph_env(domain),
        )
    assert out.returncode == 0, out.stderr
    node = json.loads(out.stdout.strip().splitlines()[-1])
    for (t, _m, _s, reason, held), command in zip(calls['steps'], node['sends'], strict=True):
        assert (command is not None) == bool(reason[0] != NONE), f'at t = {t:.3f} s'
        if command is not None:
            assert np.allclose(command, held[0], rtol=0, atol=1e-12)
    assert node['counters']['sent'] == sum(c is not None for c in node['sends'])
    assert node['counters']['samples'] == len(calls['steps'])
