"""The example bags in bags/, and the tools a user points at them: compare, plot, replay; and the
recorder's record-everything mode with a best-effort publisher."""

from __future__ import annotations

import json
import time

import pytest
from bagtools import ros_domain, start, stop, wait_subscribed
from conftest import ROOT, run_quad

from quad_bag.qos import parse_profiles
from quad_bag.store import read_bag
from quad_lab.core.scenarios import get_scenario

PERIODIC, EVENT = ROOT / 'bags' / 'demo' / 'periodic', ROOT / 'bags' / 'demo' / 'event'


def test_example_bags_are_small_and_finished():
    size = sum(p.stat().st_size for p in (ROOT / 'bags').rglob('*') if p.is_file())
    assert size < 5 * 2**20
    for bag in (PERIODIC, EVENT):
        assert read_bag(bag, allow_incomplete=False).complete


def test_compare_on_the_example_bags_prints_the_reduction_and_both_rms():
    out = run_quad('bag', 'compare', str(PERIODIC), str(EVENT))
    assert out.returncode == 0, out.stderr
    assert 'fewer than A' in out.stdout and out.stdout.count('tracking RMS') == 1
    js = json.loads(run_quad('bag', 'compare', str(PERIODIC), str(EVENT), '--json').stdout)
    assert js['reduction_pct'] > 80
    assert js['a']['tracking']['rms_m'] < 0.05 and js['b']['tracking']['rms_m'] < 0.05
    assert js['b']['tracking']['rms_m'] <= 1.2 * js['a']['tracking']['rms_m']


def test_plot_writes_the_four_figures(tmp_path):
    out = run_quad('bag', 'plot', str(EVENT), '--out', str(tmp_path / 'plots'), '--json')
    assert out.returncode == 0, out.stderr
    files = json.loads(out.stdout)
    assert set(files) == {'position', 'attitude', 'control', 'inter_event'}
    for f in files.values():
        with open(f, 'rb') as fh:
            assert fh.read(8) == b'\x89PNG\r\n\x1a\n'


def test_replay_of_a_periodic_flight():
    periodic = json.loads(
        run_quad(
            'replay',
            str(PERIODIC),
            '--trigger',
            'relative',
            '--trigger-param',
            'margin_thrust=0.0',
            '--trigger-param',
            'margin_torque=0.0',
            '--trigger-param',
            'min_inter_event_s=0.0',
            '--json',
        ).stdout
    )
    # Zero thresholds send at every sample (the first always; then any change fires).
    assert periodic['would_send']['sent'] >= 0.95 * periodic['samples']
    # Each recorded command's stamp is its sampling instant: the same controller on the inputs
    # logged before it gives the same command, bit for bit but where two topics raced (measured
    # 2005 of 2007 samples in the example bags of 2026-12-21).
    assert periodic['alignment'] == 'sample_stamps'
    difference = periodic['command_difference']
    assert difference['identical_samples'] >= 0.99 * periodic['samples'], difference
    # A 20 % change of one gain is far from that (the few raced samples of this bag differ by up
    # to 4 mN m): the replay tells controllers apart.
    detuned = json.loads(
        run_quad('replay', str(PERIODIC), '--trigger', 'periodic', '--controller-param', 'kp_rp=72', '--json').stdout
    )
    assert detuned['command_difference']['identical_samples'] < 0.1 * detuned['samples']
    assert detuned['command_difference']['rms']['tau_x'] > 3 * difference['rms']['tau_x']
    demo = json.loads(run_quad('replay', str(PERIODIC), '--json').stdout)
    assert demo['would_send']['sent'] < 0.3 * demo['samples']
    # On the recorded sampling instants (10 ms apart give or take the node's timer jitter) the
    # trigger's bounds hold to its half-sample slack.
    bounds = get_scenario('demo').trigger_params
    assert demo['would_send']['min_inter_event_s'] >= bounds['min_inter_event_s'] - 0.005
    assert demo['would_send']['max_inter_event_s'] <= bounds['max_silence_s'] + 0.005
    assert len(demo['send_times_s']) == demo['would_send']['sent']


@pytest.mark.graph
def test_recorder_records_every_topic_as_it_appears_with_the_offered_qos(tmp_path):
    from geometry_msgs.msg import WrenchStamped
    from rclpy.qos import qos_profile_sensor_data

    out = tmp_path / 'all'
    with ros_domain() as (dom, node):
        rec = start(dom, 'quad_bag', 'recorder', {'output': str(out), 'discovery_period_s': 0.1})
        time.sleep(1.5)
        pub = node.create_publisher(WrenchStamped, '/late_best_effort', qos_profile_sensor_data)
        wait_subscribed(node, ['/late_best_effort'], 'recorder', rec)
        for _k in range(50):
            pub.publish(WrenchStamped())
            time.sleep(0.01)
        time.sleep(0.5)
        log = stop(rec)
    assert rec.returncode == 0, log
    bag = read_bag(out, allow_incomplete=False)
    assert bag.topics['/late_best_effort'].count >= 45  # best effort: a loss is allowed, none expected
    assert parse_profiles(bag.topics['/late_best_effort'].qos_yaml)[0]['reliability'] == 'best_effort'
