"""The Foxglove layout for our bags (docs/foxglove/): every panel the layout arranges is
configured, and every topic a panel reads is one that ./quad fly --record records. (Foxglove
itself is not on this machine: the layout is checked against our topics, not loaded.)"""

import json

from conftest import ROOT

from quad_bringup.graph import RECORDED

LAYOUT = ROOT / 'docs' / 'foxglove' / 'quad_cascade_layout.json'


def _panels(tree):
    if isinstance(tree, str):
        return [tree]
    return _panels(tree['first']) + _panels(tree['second'])


def test_every_arranged_panel_is_configured_and_reads_a_recorded_topic():
    layout = json.loads(LAYOUT.read_text())
    panels = _panels(layout['layout'])
    assert sorted(panels) == sorted(layout['configById'])
    recorded = {'/' + t.lstrip('/') for t, _ in RECORDED}
    read = set()
    for config in layout['configById'].values():
        read |= set(config.get('topics', {}))
        read |= {p['value'].split('.', 1)[0] for p in config.get('paths', [])}
        if 'topicPath' in config:
            read.add(config['topicPath'])
    assert read and read <= recorded, read - recorded
    assert {'/position_controller/flown_path', '/odom', '/control', '/reference'} <= read
