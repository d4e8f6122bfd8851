"""make demo's comparison comes from two bags that rosbags reads completely."""

import json
from pathlib import Path

import pytest
from conftest import run_quad
from rosbags.highlevel import AnyReader

pytestmark = [pytest.mark.graph, pytest.mark.slow]


def test_demo_records_both_flights_and_builds_its_table_from_the_bags(tmp_path):
    out = run_quad('demo', '--duration', '6', '--out', str(tmp_path / 'demo'), '--json', timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    result = json.loads(out.stdout)
    control = {}
    for mode in ('periodic', 'event'):
        bag = Path(result['bags'][mode])
        counts = {}
        with AnyReader([bag]) as reader:
            for conn, _, raw in reader.messages():
                reader.deserialize(raw, conn.msgtype)
                counts[conn.topic] = counts.get(conn.topic, 0) + 1
            assert sum(counts.values()) == reader.message_count
        report = result[mode]
        # The table's numbers are the bag's: control counts equal what the sender sent, but for
        # what the recorder counted as sent and never received (a starved machine drops some).
        assert report['topics']['control']['count'] == counts['/control']
        missed = report['control']['recorder_missed']
        assert report['control']['sender_sent'] == counts['/control'] + missed
        assert missed <= 0.1 * report['control']['sender_sent']
        assert report['tracking']['rms_m'] < 0.05
        control[mode] = counts['/control']
    # The saving, from the counts another reader took from the two bags.
    assert result['reduction_pct'] == pytest.approx(100 * (1 - control['event'] / control['periodic']))
    assert result['reduction_pct'] > 70
    compare = run_quad('bag', 'compare', result['bags']['periodic'], result['bags']['event'], '--json')
    assert compare.returncode == 0, compare.stderr
    assert json.loads(compare.stdout)['reduction_pct'] == result['reduction_pct']


def test_demo_on_synchronous_time_sends_what_the_headless_run_sends(tmp_path):
    from quad_lab.core.lockstep import simulate
    from quad_lab.core.scenarios import get_scenario

    out = run_quad('demo', '--sync', '--duration', '6', '--out', str(tmp_path / 'demo'), '--json', timeout=300)
    assert out.returncode == 0, out.stderr[-3000:]
    result = json.loads(out.stdout)
    for mode in ('periodic', 'event'):
        headless = simulate(get_scenario('demo'), mode, duration_s=6.0).report()
        control = result[mode]['control']
        # Sample for sample the headless run: the same commands, and the bag holds every one.
        assert control['sender_sent'] == headless['control']['sent'], mode
        assert result[mode]['topics']['control']['count'] == headless['control']['sent'], mode
    assert result['reduction_pct'] > 90
