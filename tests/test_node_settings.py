"""The nodes' own settings are one schema each (`core/settings.py` of each domain package,
`settings.py` of quad_bag and quad_cascade), declared by one helper
(quad_node_framework.node_support.declare_settings): built in-process on a private context, each
node declares every field of its schema with the schema's default, description and live flag,
refuses a bad value at start with one line, takes a live set only of the settings it names live,
and holds a setting's extra rule live as at start."""

from __future__ import annotations

import dataclasses

import pytest
from conftest import private_ros_context
from rclpy.parameter import Parameter

from quad_attitude_ctl.attitude_node import AttitudeNode
from quad_attitude_ctl.core.settings import AttitudeSettings
from quad_bag.player_node import PlayerNode
from quad_bag.recorder_node import RecorderNode
from quad_bag.settings import PlayerSettings, RecorderSettings
from quad_bag.store import BagWriter
from quad_cascade.example_planner import ExamplePlanner
from quad_cascade.lifecycle_manager import LifecycleManager
from quad_cascade.settings import ExamplePlannerSettings, LifecycleManagerSettings
from quad_core.params import ParameterError, fields_of, param
from quad_node_framework.node_support import QuadNode, StartupError, declare_settings
from quad_plant.core.settings import PlantSettings
from quad_plant.plant_node import PlantNode
from quad_position_ctl.core.settings import PositionSettings
from quad_position_ctl.position_node import PositionNode

NODES = ((PlantNode, PlantSettings), (AttitudeNode, AttitudeSettings), (PositionNode, PositionSettings))


@pytest.fixture(scope='module')
def context():
    with private_ros_context() as ctx:
        yield ctx


def _default(f: dataclasses.Field):
    value = f.default_factory() if f.default_factory is not dataclasses.MISSING else f.default
    return list(value) if isinstance(value, tuple) else value


NODES += ((RecorderNode, RecorderSettings), (PlayerNode, PlayerSettings))
NODES += ((LifecycleManager, LifecycleManagerSettings), (ExamplePlanner, ExamplePlannerSettings))
# The settings docs/parameters.md lists as live; every other one of the schemas is read-only.
LIVE = {
    AttitudeNode: ('mode', 'plant_command_timeout_s'),
    PositionNode: ('odom_timeout_s', 'reference_timeout_s', 'reference_offset'),
}


@pytest.mark.parametrize(('node_class', 'schema'), NODES, ids=lambda x: getattr(x, '__name__', ''))
def test_each_node_declares_its_schema_with_its_defaults_and_descriptions(context, node_class, schema, tmp_path):
    BagWriter(tmp_path / 'tiny').close()
    given = {RecorderNode: {'output': str(tmp_path / 'rec')}, PlayerNode: {'bag': str(tmp_path / 'tiny')}}
    given = given.get(node_class, {})
    node = node_class(context=context, parameter_overrides=[Parameter(k, value=v) for k, v in given.items()])
    try:
        for f in fields_of(schema):
            assert node.get_parameter(f.name).value == given.get(f.name, _default(f)), f.name
            assert node.describe_parameter(f.name).description == f.metadata['description']
            assert node.describe_parameter(f.name).read_only == (f.name not in LIVE.get(node_class, ())), f.name
    finally:
        if node_class is RecorderNode:
            node.writer.close()
        node.destroy_node()


@pytest.mark.parametrize(
    ('node_class', 'name', 'value', 'says'),
    [
        (PlantNode, 'physics_dt', -5.0, 'parameter physics_dt=-5.0 is below its minimum 1e-05'),
        (PlantNode, 'initial_position', [0.0, 1.0], 'parameter initial_position needs 3 values, got 2'),
        (PlantNode, 'control_reliability', 'sometimes', "parameter control_reliability='sometimes' is not one of"),
        (AttitudeNode, 'controller', 'pid9000', "parameter controller='pid9000' is not one of"),
        (AttitudeNode, 'trigger', 'periodic', "parameter trigger='periodic' is not one of"),
        (PositionNode, 'reference_offset', [1.0], 'parameter reference_offset needs 3 values, got 1'),
        (PositionNode, 'reference', 'nowhere', "parameter reference='nowhere' is not one of"),
        (RecorderNode, 'types', ['std_msgs/msg/String'], 'parameter types has 1 entries for 0 topics'),
        (PlayerNode, 'rate', 0.0, 'parameter rate=0.0 is below its minimum 0.001'),
        (ExamplePlanner, 'waypoints', [1.0, 2.0], 'parameter waypoints needs x, y, z triplets, got 2 values'),
    ],
)
def test_a_bad_setting_stops_the_node_at_start_with_one_line(context, node_class, name, value, says):
    with pytest.raises(StartupError) as e:
        node_class(context=context, parameter_overrides=[Parameter(name, value=value)])
    assert str(e.value).startswith(says) and '\n' not in str(e.value), e.value


def test_the_plant_holds_the_rules_between_its_settings_at_start(context):
    mismatched = [Parameter('use_sim_time', value=True), Parameter('sync', value=True)]
    mismatched.append(Parameter('sync_rates_hz', value=[50.0]))
    with pytest.raises(StartupError, match='sync_loops has 2 names but sync_rates_hz 1 rates'):
        PlantNode(context=context, parameter_overrides=mismatched)
    # Off sync the loops' list is not read, so its length is no rule there.
    node = PlantNode(context=context, parameter_overrides=[Parameter('sync_rates_hz', value=[50.0])])
    node.destroy_node()


def test_only_the_settings_named_live_take_a_set_and_their_rules_hold_live(context):
    node = AttitudeNode(
        context=context, parameter_overrides=[Parameter('mode', value='event'), Parameter('trigger', value='lowpass')]
    )
    try:
        assert not node.set_parameters([Parameter('rate_hz', value=10.0)])[0].successful  # read-only
        assert node.rate == 100.0
        refused = node.set_parameters([Parameter('plant_command_timeout_s', value=0.1)])[0]
        assert not refused.successful and 'not shorter than the plant command_timeout_s' in refused.reason
        assert node.plant_timeout == 1.0
        assert node.set_parameters([Parameter('plant_command_timeout_s', value=5.0)])[0].successful
        assert node.plant_timeout == 5.0
        assert node.set_parameters([Parameter('mode', value='periodic')])[0].successful and node.mode == 'periodic'
    finally:
        node.destroy_node()


@dataclasses.dataclass(frozen=True)
class _Toy:
    part: str = param('a', 'a part chosen at run time')
    gain: float = param(1.0, 'a live gain', 0.0, 10.0)
    limit: float = param(5.0, 'a read-only limit', 0.0, 100.0)


class _ToyNode(QuadNode):
    def __init__(self, context, overrides=()) -> None:
        super().__init__('toy', context=context, parameter_overrides=list(overrides))
        self.applied = []
        self.settings = declare_settings(
            self,
            _Toy,
            choices={'part': ('a', 'b')},
            live={'gain': self.applied.append},
            checks={'gain': self._below_limit},
        )

    @staticmethod
    def _below_limit(gain: float) -> None:
        if gain >= 5.0:
            raise ParameterError(f'gain={gain:g} is not below 5')


def test_declare_settings_choices_live_sets_and_checks(context):
    node = _ToyNode(context, [Parameter('part', value='b')])
    try:
        assert node.settings == _Toy(part='b')
        assert node.set_parameters([Parameter('gain', value=2.5)])[0].successful and node.applied == [2.5]
        refused = node.set_parameters([Parameter('gain', value=6.0)])[0]  # in range, against the check
        assert not refused.successful and refused.reason == 'parameter gain=6 is not below 5'
        assert not node.set_parameters([Parameter('gain', value=11.0)])[0].successful  # out of range
        assert not node.set_parameters([Parameter('limit', value=50.0)])[0].successful  # read-only
        assert node.applied == [2.5] and node.get_parameter('gain').value == 2.5
    finally:
        node.destroy_node()
    with pytest.raises(StartupError, match="parameter part='c' is not one of a, b"):
        _ToyNode(context, [Parameter('part', value='c')])
    with pytest.raises(StartupError, match='parameter gain=7 is not below 5'):
        _ToyNode(context, [Parameter('gain', value=7.0)])
