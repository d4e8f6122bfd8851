"""The failsafe chain over the graph (docs/failsafes.md): nodes SIGKILLed mid-flight, the others'
failsafes engaging within their timeouts, the flight recovering when the node comes back, and
flights that would cut their own motors refused at start."""

import re
from pathlib import Path

import numpy as np
import pytest
import yaml
from conftest import flew_to_the_end, kill_node, restart_node, run_quad

from quad_bag import report
from quad_bag.store import iter_decoded, read_bag
from quad_cascade.launch_checks import check_params_file
from quad_core.params import ParameterError
from quad_lab.core.scenarios import get_scenario
from quad_plant.plant_node import MAX_CATCH_UP_S
from quad_position_ctl.core.failsafe import CANNOT_FLY
from quad_runner.graph import fly

BLIP_S = 0.5  # an odometry outage shorter than this is a loaded machine's, not a lost plant


def _failsafe_timeline(bag) -> list[tuple[float, str]]:
    """(log time s, state) at each change of the attitude failsafe (published at once on a change)."""
    topic = report.find_topic(bag, 'attitude_controller/transmissions')
    out = []
    for record, msg in iter_decoded(bag, topic):
        state = next((kv.value for kv in msg.values if kv.key == 'failsafe'), None)
        if state is not None and (not out or out[-1][1] != state):
            out.append((record.log_ns * 1e-9, state))
    return out


def _first_log_time(log: Path, text: str, after: float) -> float:
    """The ROS log stamp (s) of the first line of log after `after` that contains text."""
    for line in log.read_text().splitlines():
        if text in line and (t := float(line.split('[')[2].split(']')[0])) > after:
            return t
    raise AssertionError(f'{log.name}: no line with {text!r} after {after}')


def _age_at(log: Path, line: str, after: float) -> float:
    """The input age (s) a node logged when it engaged a failsafe, in the first line of log after
    `after` that matches the regular expression line (its group 1 is the age)."""
    for text in log.read_text().splitlines():
        found = re.search(line, text)
        if found and float(text.split('[')[2].split(']')[0]) > after:
            return float(found.group(1))
    raise AssertionError(f'{log.name}: no line matching {line!r} after {after}')


def _caught_in_time(age_s: float, timeout_s: float, check_gap_s: float) -> bool:
    """A watchdog that checks an input's age every check_gap_s at most engages at an age past
    its timeout by no more than that gap (the age is logged to 10 ms)."""
    return timeout_s - 0.005 <= age_s <= timeout_s + check_gap_s + 0.005


def _attitude_gap(f) -> float:
    """The attitude loop's longest time between two samples in this flight (it checks its
    inputs' ages at each sample)."""
    return f.node_stats['attitude_controller']['loop']['max_interval_s']


def _without_odom_blips(timeline: list[tuple[float, str]]) -> list[tuple[float, str]]:
    """The timeline without odom_lost episodes shorter than BLIP_S (a loaded machine can delay
    odometry past its 0.25 s timeout, most of all while a node restarts), repeats merged."""
    out = []
    for k, (t, state) in enumerate(timeline):
        t_next = timeline[k + 1][0] if k + 1 < len(timeline) else float('inf')
        if state == 'odom_lost' and t_next - t < BLIP_S:
            continue
        if not out or out[-1][1] != state:
            out.append((t, state))
    return out


def _log_times(bag, name: str) -> list[float]:
    topic = report.find_topic(bag, name)
    return [r.log_ns * 1e-9 for r, _ in iter_decoded(bag, topic)]


def _positions(bag) -> tuple[np.ndarray, np.ndarray]:
    """The log times (s) and the (N, 3) positions (m) of the bag's odometry."""
    topic = report.find_topic(bag, 'odom')
    rows = [(r.log_ns * 1e-9, m.pose.pose.position) for r, m in iter_decoded(bag, topic)]
    return np.array([t for t, _ in rows]), np.array([(p.x, p.y, p.z) for _, p in rows])


def _heights(bag) -> tuple[np.ndarray, np.ndarray]:
    times, position = _positions(bag)
    return times, position[:, 2]


@pytest.mark.graph
def test_a_killed_position_controller_lands_the_vehicle_and_its_restart_flies_again(tmp_path):
    bag_dir = tmp_path / 'bag'
    f = fly(
        get_scenario('demo'),
        'event',
        20.0,  # a restarted node took 5 s to start on a slow machine; 3 s of flight must follow it
        workdir=tmp_path / 'run',
        record=bag_dir,
        actions=[(3.0, kill_node('position_controller')), (8.0, restart_node('position_controller'))],
    )
    (_, t_kill), (_, t_back) = f.actions
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    bag = read_bag(bag_dir)
    raw = _failsafe_timeline(bag)
    timeline = _without_odom_blips(raw)
    states = [s for _, s in timeline]
    assert states[:4] == ['nominal', 'descend', 'landed', 'nominal'], timeline
    assert states.count('landed') == 1, timeline
    t_descend, t_landed, t_nominal = (t for t, _ in timeline[1:4])
    # The setpoint timeout is 0.5 s from the last setpoint (in CI it came at least 0.1 s before the
    # kill time the runner takes); the descent from 1 m at 0.5 m/s
    # takes about 2 s.
    last_setpoint = max(t for t in _log_times(bag, 'attitude_setpoint') if t < t_kill + 0.3)
    assert t_descend - last_setpoint >= 0.5 - 0.05, (t_kill, last_setpoint, t_descend)
    # Caught by the loop's own clock: at most one of its sample gaps (as measured) after the timeout.
    attitude_log = tmp_path / 'run' / 'attitude_controller.log'
    age = _age_at(attitude_log, r'failsafe: descend \(setpoint (\d+\.\d+) s old', t_kill)
    assert _caught_in_time(age, 0.5, _attitude_gap(f)), (age, _attitude_gap(f))
    assert t_landed - t_descend < 4.0
    assert t_nominal > t_back
    times, z = _heights(bag)
    on_ground = (times > t_landed + 0.2) & (times < t_back)
    assert np.all(np.abs(z[on_ground]) < 0.02), z[on_ground]
    later = z[times > t_nominal + 3.0]
    assert later.size and np.max(later) > 0.7, (t_nominal, times[-1])  # took off again towards 1 m
    fs = f.report['failsafe']
    assert flew_to_the_end(fs['plant']), fs['plant']
    # An odometry blip while landed returns to landed and counts a second entry (once in CI, with
    # the restarting node's start on a slow machine): the counter must agree with the bag.
    landings = sum(1 for _, s in raw if s == 'landed')
    assert fs['attitude_controller']['state'] == 'nominal' and fs['attitude_controller']['landed'] == landings, raw


@pytest.mark.graph
def test_a_killed_attitude_controller_with_motors_off_chosen_drops_the_vehicle_after_the_plant_timeout(tmp_path):
    def take_off(view):
        return view.client.call_trigger('position_controller/takeoff')

    actions = [(2.0, kill_node('attitude_controller')), (5.5, take_off)]
    plant_params = {'fallback.on_command_loss': 'motors_off'}  # not the default: the choice to fall
    f = fly(get_scenario('demo'), 'event', 6.0, workdir=tmp_path, actions=actions, extra_params={'plant': plant_params})
    (_, t_kill), (_, answer) = f.actions
    # The position loop learns from the plant's vehicle_state that nothing it asks can be flown.
    assert not answer.success and answer.message in CANNOT_FLY.values(), answer
    assert f.exit_codes['attitude_controller'] == -9 and f.exit_codes['plant'] == 0
    log = (Path(tmp_path) / 'plant.log').read_text()
    # command_timeout_s = 1 s of the plant's time after the last command, which advances at most
    # MAX_CATCH_UP_S between two of its checks (a starved plant falls behind instead).
    silent = _age_at(Path(tmp_path) / 'plant.log', r'no control for (\d+\.\d+) s .* motors off', t_kill)
    assert _caught_in_time(silent, 1.0, MAX_CATCH_UP_S), (silent, log)
    fs = f.report['failsafe']['plant']
    assert fs['motors_off'] == 1
    # From 1 m with the motors off: a 4.4 m/s touchdown, a crash, about 0.45 s after.
    assert fs['state'] == 'crashed' and fs['crashed']['speed_m_s'] == pytest.approx(4.4, rel=0.1)
    assert 'crashed at t =' in log


@pytest.mark.graph
def test_a_killed_attitude_controller_under_the_shipped_defaults_lands_near_where_it_was_and_its_restart_flies(
    tmp_path,
):
    # The shipped demo_event.yaml's plant: the vehicle-side fallback brakes, levels and lands it.
    f = fly(
        get_scenario('demo'),
        'event',
        14.0,
        workdir=tmp_path / 'run',
        record=tmp_path / 'bag',
        actions=[(3.0, kill_node('attitude_controller')), (3.05, restart_node('attitude_controller'))],
    )
    (_, t_kill), _ = f.actions
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    log = tmp_path / 'run' / 'plant.log'
    t_levelling = _first_log_time(log, 'levelling and descending', t_kill)
    # command_timeout_s = 1 s of the plant's time after the last command (as above).
    silent = _age_at(log, r'no control for (\d+\.\d+) s .* levelling and descending', t_kill)
    assert _caught_in_time(silent, 1.0, MAX_CATCH_UP_S), silent
    t_back = _first_log_time(log, 'motors on', t_levelling)
    fs = f.report['failsafe']['plant']
    # The attitude loop stops first, so on a loaded machine the plant can outlive its last command by
    # the timeout and engage the fallback once more, after the flight (as flew_to_the_end allows).
    after_the_flight = fs['fallback_descents'] == 2 and fs['state'] in ('levelling', 'landed')
    assert not fs['crashed'] and ((fs['fallback_descents'], fs['state']) == (1, 'flying') or after_the_flight), fs
    times, position = _positions(read_bag(tmp_path / 'bag'))
    z = position[:, 2]
    outage = (times > t_kill) & (times < t_back)
    assert np.max(z[outage]) < 1.3, 'the fallback descends'  # from the 1 m circle
    # It brakes: from where the commands stopped (the timeout before the fallback engaged) it stays
    # within 1.5 m until the restarted loop takes it back (1 m without braking, idle; 4 m loaded).
    stopped = position[np.searchsorted(times, t_levelling - 1.0)]
    drift = np.hypot(*(position[outage][:, :2] - stopped[:2]).T)
    assert drift.max() < 1.5, drift.max()
    assert t_back + 3.0 < times[-1] and np.max(z[times > t_back + 3.0]) > 0.7  # flies the circle again


def test_fly_and_the_launch_file_refuse_a_heartbeat_the_plant_would_not_wait_for(tmp_path):
    slow = tmp_path / 'slow.yaml'
    slow.write_text(
        yaml.safe_dump(
            {'/**/attitude_controller': {'ros__parameters': {'trigger': 'relative', 'relative.max_silence_s': 1.5}}}
        )
    )
    out = run_quad('fly', '--scenario', 'demo', '--mode', 'event', '--trigger-file', str(slow), '--duration', '1')
    assert out.returncode == 2, out.stderr
    lines = [line for line in out.stderr.splitlines() if line.startswith('quad:')]
    assert len(lines) == 1 and 'max_silence_s = 1.5 s' in lines[0] and 'command_timeout_s (1 s)' in lines[0]
    with pytest.raises(ParameterError, match=r'max_silence_s = 1\.5 s'):
        check_params_file(str(slow), 'event')
    check_params_file(str(slow), 'periodic')  # periodic sends every sample: nothing to refuse


@pytest.mark.graph
def test_a_killed_plant_is_lost_odometry_and_its_restart_hands_control_back(tmp_path):
    """No odometry: the attitude loop goes odom_lost (level thrust, then idle) within its
    timeout and the position loop stops its setpoints; the plant restarted (a fresh vehicle
    at the start position), both fly again, the attitude controller re-initialised."""
    bag_dir = tmp_path / 'bag'
    f = fly(
        get_scenario('demo'),
        'event',
        12.0,
        workdir=tmp_path / 'run',
        record=bag_dir,
        actions=[(3.0, kill_node('plant')), (6.0, restart_node('plant'))],
    )
    (_, t_kill), (_, t_back) = f.actions
    assert set(f.exit_codes.values()) == {0}, f.failed_nodes()
    timeline = _without_odom_blips(_failsafe_timeline(read_bag(bag_dir)))
    states = [s for _, s in timeline]
    assert states[:2] == ['nominal', 'odom_lost'] and states[-1] == 'nominal', timeline
    # When the loop engaged it, by its own log line (wall clock, as t_kill): the bag's log time
    # adds the recorder's delivery, 0.75 s once in a fresh-clone run (0.99 s after the kill where
    # the loop had logged 0.25 s).
    attitude_log = tmp_path / 'run' / 'attitude_controller.log'
    t_lost = _first_log_time(attitude_log, 'failsafe: odom_lost', t_kill)
    age = _age_at(attitude_log, r'failsafe: odom_lost \(setpoint \d+\.\d+ s old, odom (\d+\.\d+) s old', t_kill)
    assert _caught_in_time(age, 0.25, _attitude_gap(f)), (age, _attitude_gap(f))
    assert timeline[1][0] >= t_lost - 0.05  # and the bag has it after that
    assert timeline[-1][0] > t_back
    position = f.node_stats['position_controller']['failsafe']
    # Once in flight; once more if the plant, stopped with it at the end, went first.
    assert position['odom_lost'] in (1, 2)
    log = (Path(tmp_path) / 'run' / 'position_controller.log').read_text()
    assert 'odometry lost' in log and 'odometry back: controller re-initialised' in log
