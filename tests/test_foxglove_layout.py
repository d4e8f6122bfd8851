"""The Foxglove layout for our bags (docs/foxglove/): every panel the layout arranges is
configured with the fields its panel's config type declares, and every topic a panel reads is
one that ./quad fly --record records. (Foxglove itself is not on this machine: the layout is
checked against our topics and against the config types of the open-source Foxglove Studio
code, kept in Lichtblick, not loaded.)"""

import json

from conftest import ROOT

from quad_runner.graph import RECORDED

LAYOUT = ROOT / 'docs' / 'foxglove' / 'quad_cascade_layout.json'


# The fields of each panel's config type (Foxglove Studio / Lichtblick: PlotConfig and
# PlotPath, RawMessagesPanelConfig, the 3D panel's RendererConfig and CameraState) and of a
# layout (LayoutData), optional ones left out.
LAYOUT_FIELDS = {'configById', 'layout', 'globalVariables', 'playbackConfig'}
PANEL_FIELDS = {
    'Plot': {
        'paths',
        'showLegend',
        'legendDisplay',
        'showPlotValuesInLegend',
        'showXAxisLabels',
        'showYAxisLabels',
        'isSynced',
        'xAxisVal',
        'sidebarDimension',
    },
    'RawMessages': {'diffEnabled', 'diffMethod', 'diffTopicPath', 'showFullMessageForDiff', 'topicPath', 'fontSize'},
    '3D': {'cameraState', 'followMode', 'followTf', 'scene', 'transforms', 'topics', 'layers', 'publish', 'imageMode'},
}
PLOT_PATH_FIELDS = {'value', 'enabled', 'timestampMethod'}
CAMERA_FIELDS = {
    'distance',
    'perspective',
    'phi',
    'target',
    'targetOffset',
    'targetOrientation',
    'thetaOffset',
    'fovy',
    'near',
    'far',
}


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


def test_every_panel_has_the_fields_of_its_config_type():
    layout = json.loads(LAYOUT.read_text())
    assert set(layout) >= LAYOUT_FIELDS
    for panel_id, config in layout['configById'].items():
        kind = panel_id.split('!', 1)[0]
        assert PANEL_FIELDS[kind] <= set(config), (panel_id, PANEL_FIELDS[kind] - set(config))
        for path in config.get('paths', []):
            assert set(path) >= PLOT_PATH_FIELDS and path['timestampMethod'] in ('receiveTime', 'headerStamp'), path
        if kind == '3D':
            assert set(config['cameraState']) >= CAMERA_FIELDS
            assert config['followMode'] in ('follow-pose', 'follow-position', 'follow-none')
            assert config['followTf'] == 'odom'  # the frame our odometry, paths and marker are in
