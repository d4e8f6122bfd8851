"""/diagnostics: each node of a (namespaced) flight publishes a DiagnosticArray once a second
with its status, input rates and counters, hardware_id = the vehicle's namespace; the recorder
keeps it in the bag (README, "Topics")."""

import pytest
from diagnostic_msgs.msg import DiagnosticStatus

from quad_bag.store import iter_decoded, read_bag
from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly

pytestmark = pytest.mark.graph


def test_every_node_reports_on_diagnostics_with_the_namespace_as_hardware_id(tmp_path):
    bag_dir = tmp_path / 'bag'
    f = fly(get_scenario('demo'), 'event', 5.0, workdir=tmp_path / 'run', namespace='/uav3', record=bag_dir)
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    bag = read_bag(bag_dir)
    assert '/diagnostics' in bag.topics
    # The statuses of the flight itself: the runner stops the attitude loop first, after which the
    # others rightly see their inputs stop (the plant's watchdog, the position loop's odometry).
    end_ns = max(m.log_ns for m in bag.of('/uav3/control'))
    last = {}
    for rec, msg in iter_decoded(bag, '/diagnostics'):
        if rec.log_ns > end_ns:
            continue
        for status in msg.status:
            last[status.name] = status
    assert {'/uav3/plant', '/uav3/position_controller', '/uav3/attitude_controller'} <= set(last)
    for name in ('/uav3/plant', '/uav3/position_controller', '/uav3/attitude_controller'):
        status = last[name]
        assert status.hardware_id == '/uav3'
        # OK: nothing dropped; WARN only for samples a loaded machine made the loop miss.
        missed = status.level == DiagnosticStatus.WARN and status.message.endswith('samples missed')
        assert status.level == DiagnosticStatus.OK or missed, (name, status.message)
    values = {s: {kv.key: kv.value for kv in last[s].values} for s in last}
    att = values['/uav3/attitude_controller']
    assert att['mode'] == 'event' and int(att['sent']) > 0 and int(att['samples']) >= int(att['sent'])
    assert 50.0 < float(att['odom rate (Hz)']) < 150.0
    assert 25.0 < float(att['setpoint rate (Hz)']) < 75.0
    assert float(values['/uav3/plant']['control rate (Hz)']) > 0
    assert values['/uav3/plant']['state'] == 'flying'
    assert values['/uav3/position_controller']['reference'] == 'helix'
    # What RViz or Foxglove show, recorded in the same bag, in the odometry frame.
    paths = {}
    for name in ('flown_path', 'reference_path'):
        msgs = [m for _, m in iter_decoded(bag, f'/uav3/position_controller/{name}')]
        assert len(msgs) >= 5 and all(m.header.frame_id == 'odom' for m in msgs)
        assert len(msgs[-1].poses) > len(msgs[0].poses)
        paths[name] = msgs[-1]
    flown = [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in paths['flown_path'].poses]
    planned = [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in paths['reference_path'].poses]
    assert len(flown) == len(planned)
    assert max(abs(a - b) for f, r in zip(flown, planned) for a, b in zip(f, r)) < 0.1
    markers = [m for _, m in iter_decoded(bag, '/uav3/position_controller/vehicle_marker')]
    assert markers and markers[-1].header.frame_id == 'odom' and markers[-1].ns == '/uav3'
