"""Setpoints from a planner and an operator over the graph (docs/planners.md): take off from the
ground with ~/takeoff, fly a PoseStamped goal and a nav_msgs/Path, refuse a goal in another
frame, land with ~/land and end with the motors idle on the ground. On synchronous time: each request
comes at a simulated instant, and what the vehicle did is read on the same clock."""

import numpy as np
import pytest
from conftest import flew_to_the_end
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path

from quad_bag import report
from quad_bag.store import iter_decoded, read_bag
from quad_lab.core.scenarios import get_scenario
from quad_runner.graph import fly

pytestmark = pytest.mark.graph

GOAL = (1.0, 1.0, 1.5)
SQUARE = [(1.0, 0.0, 1.0), (0.0, 0.0, 1.0), (0.0, 1.0, 1.0)]
TRACKING_M = 0.1  # the demo's PD cascade under its noise and wind follows the smooth reference to this
NOISE_M = 0.03  # six standard deviations of the demo's odometry position noise


def _pose(x, y, z, frame='odom', yaw=0.0):
    ps = PoseStamped()
    ps.header.frame_id = frame
    ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = x, y, z
    ps.pose.orientation.z, ps.pose.orientation.w = np.sin(yaw / 2), np.cos(yaw / 2)
    return ps


def _service(name):
    def action(view):
        r = view.client.call_trigger(f'position_controller/{name}')
        return view.now(), r.success, r.message

    return action


def _goal(view):
    view.client.publish('goal_pose', _pose(0.0, 0.0, 3.0, frame='map'))  # another frame: refused
    view.client.publish('goal_pose', _pose(*GOAL, yaw=0.5))
    return view.now()


def _path(view):
    path = Path()
    path.header.frame_id = 'odom'
    path.poses = [_pose(*p) for p in SQUARE]
    view.client.publish('path', path)
    return view.now()


def test_take_off_fly_a_goal_and_a_path_and_land_with_motors_idle(tmp_path):
    on_ground = get_scenario('demo').with_changes(
        name='demo_ground',
        reference='hover',
        reference_params={'position': (0.0, 0.0, 0.0)},
        initial_position=(0.0, 0.0, 0.0),
    )
    bag_dir = tmp_path / 'bag'
    f = fly(
        on_ground,
        'event',
        27.0,
        workdir=tmp_path / 'run',
        record=bag_dir,
        sync=True,
        actions=[(1.0, _service('takeoff')), (5.0, _goal), (12.0, _path), (20.0, _service('land'))],
    )
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    (_, (t_up, up_ok, up_msg)), (_, t_goal), (_, t_path), (_, (t_land, land_ok, _)) = f.actions
    assert up_ok and '1 m' in up_msg and land_ok
    bag = read_bag(bag_dir)
    rows = [(r.log_ns * 1e-9, m.pose.pose.position) for r, m in iter_decoded(bag, report.find_topic(bag, 'odom'))]
    times = np.array([t for t, _ in rows])
    xyz = np.array([[p.x, p.y, p.z] for _, p in rows])

    def at(t):
        return xyz[np.searchsorted(times, t)]

    assert np.all(np.abs(xyz[times < t_up][:, 2]) < NOISE_M)  # resting on the ground before take-off
    assert at(t_goal - 0.2)[2] == pytest.approx(1.0, abs=TRACKING_M)
    assert np.linalg.norm(at(t_path - 0.2) - GOAL) < TRACKING_M
    flown = xyz[(times > t_path) & (times < t_land)]
    for corner in SQUARE:
        assert np.min(np.linalg.norm(flown - corner, axis=1)) < 0.15 + TRACKING_M, corner
    assert np.linalg.norm(at(t_land - 0.2) - SQUARE[-1]) < TRACKING_M
    assert np.all(np.abs(xyz[times > t_land + 4.5][:, 2]) < NOISE_M)  # down from 1 m in about 2.5 s
    # On synchronous time no odometry goes stale: the goal in another frame is the one drop.
    assert f.node_stats['position_controller']['dropped'] == {'goal_pose_frame': 1}
    assert flew_to_the_end(f.report['failsafe']['plant'], 'landed'), f.report['failsafe']['plant']
    last = [m.wrench.force.z for _, m in iter_decoded(bag, report.find_topic(bag, 'control'))][-1]
    assert last == 0.0  # motors idle
    assert max(f.report['failsafe']['attitude_controller'].get(k, 0) for k in ('descend', 'odom_lost')) == 0
