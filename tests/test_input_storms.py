"""Input storms and a second publisher (docs/reliability.md): an external participant sends NaN,
Inf, huge values, wrong frames, wrong joint names, non-unit quaternions and stale or future
stamps on control, attitude_setpoint, odom and reference at 1 kHz each during a flight. Nothing
is integrated (on synchronous time the flight is the clean one to the last bit), every kind is
dropped and counted, and the plant and the attitude loop report the second publisher on
their command topic."""

import pytest
from conftest import flew_to_the_end

from quad_lab.core.scenarios import get_scenario
from quad_msgs_util import interfaces
from quad_runner.graph import domain_lease, fly
from quad_testkit.faults import STORM_TOPICS, InputStorm

STORM_HZ = 1000.0


def _kinds(topic, receiver):
    """The drop counters a receiver keeps for the bad messages of one topic."""
    _, kinds = STORM_TOPICS[topic]
    malformed = {'nan', 'inf', 'huge', 'names', 'quaternion', 'empty'}
    out = {receiver if k in malformed else f'{receiver}_{k}' for k in kinds}
    return out


def _every_kind_sent(sent: dict[str, int]) -> bool:
    """The storm went through each topic's bad kinds (sent in turn) at least twice."""
    return all(sent.get(topic, 0) >= 2 * len(kinds) for topic, (_, kinds) in STORM_TOPICS.items())


def test_every_bad_message_of_the_storm_is_refused_as_malformed_or_by_its_stamp():
    parse = {
        interfaces.CONTROL: interfaces.wrench_from_msg,
        interfaces.ATTITUDE_SETPOINT: interfaces.setpoint_from_msg,
        interfaces.ODOM: interfaces.odom_from_msg,
        interfaces.REFERENCE: interfaces.reference_from_msg,
    }
    frames = {interfaces.CONTROL: 'base_link', interfaces.ATTITUDE_SETPOINT: 'base_link'}
    for topic, (factory, kinds) in STORM_TOPICS.items():
        good = factory('none', 50.0)
        assert parse[topic](good) is not None, topic
        for kind in kinds:
            m = factory(kind, 50.0)
            stamp = interfaces.stamp_to_sec(m.header.stamp)
            refused = (
                parse[topic](m) is None
                or m.header.frame_id != frames.get(topic, 'odom')
                or interfaces.stamp_problem(stamp, 50.0, 0.5) is not None
            )
            assert refused, (topic, kind)


@pytest.mark.graph
def test_a_storm_on_every_input_leaves_a_synchronous_flight_exactly_as_it_was(tmp_path):
    s = get_scenario('demo')
    clean = fly(s, 'event', 20.0, workdir=tmp_path / 'clean', sync=True)
    # Synchronous time runs faster than real time (20 s of flight in about 5 s, idle), faster than
    # a storm process starts on a loaded machine: the storm is up before the flight.
    with domain_lease() as dom:
        pass  # a free domain for both (fly leases it again)
    storm = InputStorm(dom, STORM_HZ, 120.0, True).start().wait_ready()
    try:
        stormy = fly(s, 'event', 20.0, workdir=tmp_path / 'storm', sync=True, domain=dom)
    finally:
        sent = storm.stop()
    assert _every_kind_sent(sent), sent
    digest = ('instants', 'position_sum', 'commands', 'stamp_sum', 'command_sum')
    assert [stormy.report['sync'][k] for k in digest] == [clean.report['sync'][k] for k in digest]
    assert stormy.report['tracking']['rms_m'] == clean.report['tracking']['rms_m']
    plant, attitude = stormy.node_stats['plant'], stormy.node_stats['attitude_controller']
    position = stormy.node_stats['position_controller']
    # Every kind of bad message was dropped and counted by the node that takes that topic.
    assert {k for k, n in plant['dropped'].items() if n > 0} >= _kinds('control', 'control'), plant
    dropped_at_attitude = {k.removeprefix('dropped_') for k, n in attitude.items() if k.startswith('dropped_') and n}
    assert dropped_at_attitude >= _kinds('attitude_setpoint', 'setpoint') | _kinds('odom', 'odom'), attitude
    assert {k for k, n in position['dropped'].items() if n > 0} >= _kinds('odom', 'odom'), position
    assert plant['second_publisher_episodes'] >= 1 and attitude['second_publisher_episodes'] >= 1


@pytest.mark.graph
def test_a_storm_on_wall_time_is_dropped_and_counted_and_the_flight_goes_on(tmp_path):
    """Wall time: 300 Hz per topic (bench/storm.py measures 1 kHz and the 10 % criterion,
    docs/reliability.md). A storm message that got through would fly the vehicle metres off (its
    setpoints tilt 0.3 rad at twice the hover thrust, its odometry says 5 m up)."""
    s = get_scenario('demo')
    clean = fly(s, 'periodic', 10.0, workdir=tmp_path / 'clean')
    with domain_lease() as dom:
        pass  # a free domain for both (fly leases it again)
    # Up and discovered before the flight; its 5 s window starts 2 s into it.
    storm = InputStorm(dom, 300.0, 5.0, False, on_signal=True).start().wait_ready()
    try:
        stormy = fly(
            s,
            'periodic',
            10.0,
            workdir=tmp_path / 'storm',
            record=tmp_path / 'bag',
            domain=dom,
            actions=[(2.0, lambda view: storm.go())],
        )
    except BaseException:
        storm.stop()
        raise
    sent = storm.join(60)
    # 1500 per topic asked in 5 s; beside four CPU-bound processes the storm process managed
    # 925, beside six 423: what a storm must have sent is every kind of bad message on each topic.
    assert _every_kind_sent(sent), sent
    rms, clean_rms = stormy.report['tracking']['rms_m'], clean.report['tracking']['rms_m']
    # Integrated storm messages would fly the vehicle metres off. What a loaded machine does to a
    # flight that must also take 1200 extra messages a second is not that: beside four CPU-bound
    # processes the storm flight tracked 0.036 m against the clean one's 0.011 m.
    assert rms <= max(3.0 * clean_rms, 0.1), (rms, clean_rms)
    plant, attitude = stormy.node_stats['plant'], stormy.node_stats['attitude_controller']
    assert {k for k, n in plant['dropped'].items() if n > 0} >= _kinds('control', 'control'), plant
    dropped_at_attitude = {k.removeprefix('dropped_') for k, n in attitude.items() if k.startswith('dropped_') and n}
    assert dropped_at_attitude >= _kinds('attitude_setpoint', 'setpoint') | _kinds('odom', 'odom'), attitude
    assert flew_to_the_end(plant), plant  # nothing of the storm was integrated until the flight ended
    assert plant['second_publisher_episodes'] >= 1 and attitude['second_publisher_episodes'] >= 1
    # The second publisher is an ERROR on /diagnostics, naming the topic.
    errors = _diagnostic_errors(tmp_path / 'bag')
    assert any(name.endswith('/plant') and '2 publishers on control' in m for name, m in errors), errors
    assert any(name.endswith('attitude_controller') and 'publishers on attitude_setpoint' in m for name, m in errors)


def _diagnostic_errors(bag_dir):
    from diagnostic_msgs.msg import DiagnosticStatus

    from quad_bag.store import iter_decoded, read_bag

    out = set()
    for _, msg in iter_decoded(read_bag(bag_dir), '/diagnostics'):
        out |= {(st.name, st.message) for st in msg.status if st.level == DiagnosticStatus.ERROR}
    return out
