"""Synchronous simulated time: a flight over the ROS graph is the headless lockstep, sample for
sample. The plant advances only when every loop due at an instant has finished it, so the same
instants are measured with the same noise draws, the same commands are sent at the same
instants, and the vehicle flies the same path, whatever the load on the machine.

Compared (docs/architecture.md): the number of instants and the sum of the true positions at
them, the number of commands the plant received, the sum of their stamps and of their values,
against the same sums of the headless run; the flight report's count of control messages the
sender sent and its split into rule sends and heartbeats; and its tracking RMS."""

import numpy as np
import pytest

from quad_attitude_ctl.core.inner_loop import InnerLoop
from quad_attitude_ctl.core.triggers import EVENT, HEARTBEAT, NONE
from quad_lab.core.lockstep import simulate
from quad_lab.core.scenarios import SCENARIOS, get_scenario
from quad_runner.graph import fly

pytestmark = pytest.mark.graph


def headless_digest(s, mode: str, duration_s: float) -> dict:
    """The plant's sync digest, computed from a headless run of the same scenario."""
    sent = []
    original = InnerLoop.step

    def step(self, t, meas, setpoint):
        reason = original(self, t, meas, setpoint)
        if reason[0] != NONE:
            sent.append((t, self.held[0].copy(), int(reason[0])))
        return reason

    mp = pytest.MonkeyPatch()
    mp.setattr(InnerLoop, 'step', step)
    try:
        r = simulate(s, mode, duration_s=duration_s)
    finally:
        mp.undo()
    return {
        'mode': mode,
        'instants': len(r.t),
        'position_sum': r.position[:, 0].sum(axis=0),
        'commands': len(sent),
        'stamp_sum': sum(t for t, _, _ in sent),
        'command_sum': np.sum([u for _, u, _ in sent], axis=0),
        'events': sum(1 for *_, why in sent if why == EVENT),
        'heartbeats': sum(1 for *_, why in sent if why == HEARTBEAT),
        'sends': sent,
        'tracking_rms_m': r.report()['tracking']['rms_m'],
    }


# The graph's inputs differ from the headless ones by rounding (the odometry carries the twist
# in the body frame, a node renormalises the quaternion and reads time in nanoseconds). A
# periodic loop contracts that difference; an event-triggered loop whose commands are held can
# amplify it between its decisions: in the demo's lowpass flight it grows from 2e-15 N m at the
# first command to 5e-8 N m after 10 s and 3e-4 N m after 20 s, when one send that was a rule's
# headless is a heartbeat at the same instant over the graph (docs/results.md, "The
# trade-off"). So event flights are held to the same instants, the same commands at the same
# stamps, and values within 10 nm per instant and 10 uN m per command.
def assert_same_flight(f, h: dict) -> None:
    g = f.report['sync']
    why = (g, {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in h.items() if k != 'sends'})
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    assert g['instants'] == h['instants'] and g['commands'] == h['commands'], why
    assert g['stamp_sum'] == pytest.approx(h['stamp_sum'], rel=1e-12, abs=1e-6), why
    event = h['mode'] == 'event'
    position_atol = 1e-8 * h['instants'] if event else 1e-9
    command_atol = 1e-5 * h['commands'] if event else 1e-9
    assert np.allclose(g['position_sum'], h['position_sum'], rtol=1e-9, atol=position_atol), why
    assert np.allclose(g['command_sum'], h['command_sum'], rtol=1e-9, atol=command_atol), why
    sender = f.node_stats['attitude_controller']
    assert sender['sent'] == h['commands'] and sender['events'] == h['events'], (sender, h)
    assert sender['heartbeats'] == h['heartbeats'], (sender, h)
    assert sender['samples_missed'] == 0
    # What a user reads in the flight report (messages counted by the instant they belong to).
    control = f.report['control']
    assert control['sent'] == h['commands'] and control['events'] == h['events'], control
    assert control['heartbeats'] == h['heartbeats'], control
    # Scored as ./quad sim scores it: the true state at every instant against the reference.
    tracking = f.report['tracking']
    assert tracking['source'] == 'ground_truth', tracking
    rel = 1e-6 if event else 1e-9
    assert tracking['rms_m'] == pytest.approx(h['tracking_rms_m'], rel=rel), (tracking, h['tracking_rms_m'])


# Periodic: the whole 20 s. Event: the first 10 s, before the amplified rounding (above) can
# turn a decision.
DEMO_S = {'periodic': 20.0, 'event': 10.0}


@pytest.mark.slow
@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_the_demo_over_the_graph_is_its_headless_run_for_long(mode, tmp_path):
    s = get_scenario('demo')
    f = fly(s, mode, DEMO_S[mode], workdir=tmp_path, sync=True)
    assert f.report['clock'] == 'synchronous'
    assert_same_flight(f, headless_digest(s, mode, DEMO_S[mode]))


@pytest.mark.slow
def test_paper003_event_flight_is_its_headless_run_full_length(tmp_path):
    s = get_scenario('paper003')
    f = fly(s, 'event', s.duration_s, workdir=tmp_path, sync=True)
    h = headless_digest(s, 'event', s.duration_s)
    assert_same_flight(f, h)
    assert h['commands'] <= 778 * (h['instants'] - 1) / 10000  # the paper's count, over real topics


SHORT_S = {name: (0.5 if SCENARIOS[name].inner_rate_hz >= 1000 else 2.0) for name in SCENARIOS}


@pytest.mark.parametrize('name', sorted(SCENARIOS))
@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_every_scenario_over_the_graph_is_its_headless_run(name, mode, tmp_path):
    s = get_scenario(name)
    f = fly(s, mode, SHORT_S[name], workdir=tmp_path, sync=True)
    assert_same_flight(f, headless_digest(s, mode, SHORT_S[name]))


def test_the_nodes_may_start_in_any_order(tmp_path):
    s = get_scenario('demo')
    order = ('position_controller', 'attitude_controller', 'plant')
    f = fly(s, 'event', 2.0, workdir=tmp_path, sync=True, start_order=order)
    assert_same_flight(f, headless_digest(s, 'event', 2.0))


@pytest.mark.parametrize('mode', ['periodic', 'event'])
def test_the_bag_of_a_sync_flight_holds_the_headless_commands(mode, tmp_path):
    """Recorded over the topics, message for message: the instants and values the headless run sent."""
    from quad_bag.report import flight_data
    from quad_bag.store import read_bag

    s = get_scenario('demo')
    f = fly(s, mode, 2.0, workdir=tmp_path / 'work', sync=True, record=tmp_path / 'bag')
    h = headless_digest(s, mode, 2.0)
    assert_same_flight(f, h)
    control = flight_data(read_bag(tmp_path / 'bag', allow_incomplete=False))['control']
    stamps, values = control[2], control[3]
    assert len(stamps) == len(h['sends'])
    assert np.allclose(stamps, [t for t, _, _ in h['sends']], rtol=0, atol=1e-8)
    assert np.allclose(values, [u for _, u, _ in h['sends']], rtol=1e-9, atol=1e-9)


def test_one_process_flies_the_headless_run(tmp_path):
    # The three nodes composed in one process (quad_cascade vehicle) keep the barrier's order.
    s = get_scenario('demo')
    f = fly(s, 'event', 3.0, workdir=tmp_path, sync=True, one_process=True)
    assert set(f.exit_codes) == {'vehicle'}
    assert_same_flight(f, headless_digest(s, 'event', 3.0))


def test_a_finished_sync_flight_repeats_its_last_clock_for_readers_that_lost_it(tmp_path):
    """The plant holds its clock after the last instant and repeats the final reading: ROS time
    sources read /clock best effort with a depth of one, and a reader that lost the last
    messages on a busy machine (or joins late) must still learn that the flight ended."""
    from rclpy.qos import QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from quad_msgs_util import interfaces
    from quad_runner.graph import GraphClient, Launch, domain_lease, graph_env, node_commands, stop, write_parameters

    s, stop_s = get_scenario('demo'), 0.2
    alone = {  # no runner's monitor here: each loop's output has one reader, the plant two
        'plant': {'sync_subscribers': 2},
        'position_controller': {'wait_readers': 1},
        'attitude_controller': {'wait_readers': 1},
    }
    params = write_parameters(s, 'event', tmp_path, '', None, alone, sync=True, duration_s=stop_s)
    final = stop_s + s.physics_dt
    with domain_lease() as dom:
        launch = Launch(graph_env(dom), tmp_path, 60.0)
        client = GraphClient(dom)
        try:
            heard, late = [], []

            def reading(into):
                return lambda m: into.append(interfaces.stamp_to_sec(m.clock))

            client.node.create_subscription(Clock, '/clock', reading(heard), interfaces.MONITOR_QOS)
            for name, cmd in node_commands(params, tmp_path, '', True, None, sync=True):
                launch.spawn(name, cmd)
            launch.wait_for(lambda: client.spin_and(lambda: heard and heard[-1] >= final - 1e-9), 'no end of flight')
            best_effort = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
            client.node.create_subscription(Clock, '/clock', reading(late), best_effort)
            launch.wait_for(lambda: client.spin_and(lambda: len(late) >= 2), 'the final clock was not repeated')
        finally:
            client.close()
            stop(launch.procs)
    assert late[0] == pytest.approx(final, abs=1e-9) and late[-1] == late[0]
