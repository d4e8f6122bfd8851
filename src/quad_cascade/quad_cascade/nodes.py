"""The one list of the cascade's nodes: what the launch files, the graph runner, the one-process
vehicle and the parameter tables (``./quad describe``) all read (docs/architecture.md).

Strings only, so reading the list imports no node (no rclpy, no compiled kernels): a launch
file or the runner learns what to start without paying for what it starts.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class NodeSpec:
    """One node: its ROS name, the package and executable that start it, and the class that is it
    (``module:Class``), whose constructor declares its parameters from its schemas."""

    name: str
    package: str
    executable: str
    node_class: str

    def load(self) -> Any:
        """The node class (imports the node's module: rclpy and its core)."""
        module, cls = self.node_class.split(':')
        return getattr(importlib.import_module(module), cls)


# In start order: the plant first (it owns /clock and the synchronous schedule), then the inner
# loop, then the outer loop that feeds it.
CASCADE = (
    NodeSpec('plant', 'quad_plant', 'plant', 'quad_plant.plant_node:PlantNode'),
    NodeSpec(
        'attitude_controller',
        'quad_attitude_ctl',
        'attitude_controller',
        'quad_attitude_ctl.attitude_node:AttitudeNode',
    ),
    NodeSpec(
        'position_controller',
        'quad_position_ctl',
        'position_controller',
        'quad_position_ctl.position_node:PositionNode',
    ),
)
# The bag nodes that fly beside a cascade (``record:=true``, replays).
RECORDER = NodeSpec('recorder', 'quad_bag', 'recorder', 'quad_bag.recorder_node:RecorderNode')
PLAYER = NodeSpec('player', 'quad_bag', 'player', 'quad_bag.player_node:PlayerNode')
BAG_NODES = (RECORDER, PLAYER)
# The three nodes of CASCADE composed in one process (``ros2 run quad_cascade vehicle``).
VEHICLE = NodeSpec('vehicle', 'quad_cascade', 'vehicle', 'quad_cascade.vehicle:build_vehicle')

# What a stack adds around a managed cascade: stand-ins for its lifecycle manager and planner
# (stack_example.launch.py, docs/lifecycle.md).
LIFECYCLE_MANAGER = NodeSpec(
    'lifecycle_manager', 'quad_cascade', 'lifecycle_manager', 'quad_cascade.lifecycle_manager:LifecycleManager'
)
EXAMPLE_PLANNER = NodeSpec(
    'example_planner', 'quad_cascade', 'example_planner', 'quad_cascade.example_planner:ExamplePlanner'
)
STACK_NODES = (LIFECYCLE_MANAGER, EXAMPLE_PLANNER)
# The cascade launch's arguments in the stack example: managed nodes, the outer loop following
# the planner's path, the attitude loop event-triggered.
STACK_CASCADE_ARGUMENTS = {'lifecycle': 'true', 'reference': 'topic', 'mode': 'event'}


def cascade_node(name: str) -> NodeSpec:
    """The cascade's node called name (KeyError with the known names otherwise)."""
    for spec in CASCADE:
        if spec.name == name:
            return spec
    raise KeyError(f'no cascade node {name!r}; known: {", ".join(s.name for s in CASCADE)}')
