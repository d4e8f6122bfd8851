"""The stack example's nodes' own settings (docs/parameters.md, `lifecycle_manager` and
`example_planner`): one schema each, declared field by field in this order."""

from __future__ import annotations

from dataclasses import dataclass

from quad_cascade.nodes import CASCADE
from quad_core.params import ParameterError, param
from quad_msgs_util import interfaces

# A square's three corners from the demo's start (0, 0, 1): up, across, back down to 1 m.
DEFAULT_WAYPOINTS = (1.0, 0.0, 1.5, 1.0, 1.0, 1.5, 0.0, 1.0, 1.0)


@dataclass(frozen=True)
class LifecycleManagerSettings:
    node_names: tuple[str, ...] = param(
        tuple(spec.name for spec in CASCADE),
        'the managed nodes (relative to this namespace), in bring-up order; brought down in reverse',
        any_length=True,
    )
    autostart: bool = param(True, 'configure and activate every node at start')
    transition_timeout_s: float = param(
        30.0,
        'longest wait for a node to answer get_state or take a transition (s; a node not yet there is waited for)',
        0.1,
        3600.0,
    )


@dataclass(frozen=True)
class ExamplePlannerSettings:
    waypoints: tuple[float, ...] = param(
        DEFAULT_WAYPOINTS, 'the path: x, y, z of each waypoint (m, in frame_id)', any_length=True
    )
    yaw: float = param(0.0, 'heading at every waypoint (rad)', -3.15, 3.15)
    frame_id: str = param(interfaces.WORLD_FRAME, 'frame of the path (the odometry frame)')

    def check(self, prefix: str = '') -> None:
        """The waypoints are x, y, z triplets (quad_core.params.validate calls this)."""
        if not self.waypoints or len(self.waypoints) % 3:
            raise ParameterError(f'{prefix}waypoints needs x, y, z triplets, got {len(self.waypoints)} values')
