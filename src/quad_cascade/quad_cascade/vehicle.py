"""vehicle: plant, attitude and position loops of one vehicle in one process (composition).

    ros2 run quad_cascade vehicle --ros-args --params-file demo_event.yaml [-r __ns:=/uav1]

The same three nodes as ``plant``, ``attitude_controller`` and ``position_controller``, with the
same names, parameters and topics, spun by one executor: no process boundary between the
loops, so a 1 kHz inner loop keeps its samples on a machine where three processes would fight
for the cores (docs/results.md). ``./quad fly --one-process`` flies this way.
"""

from __future__ import annotations

from rclpy.node import Node

from quad_cascade.nodes import CASCADE
from quad_core.params import ParameterError
from quad_node_framework.node_support import StartupError, run_node


def build_vehicle() -> list[Node]:
    """The three nodes, in the start order of separate processes; a bad parameter names its node."""
    nodes: list[Node] = []
    for spec in CASCADE:
        try:
            nodes.append(spec.load()())
        except (StartupError, ParameterError) as e:
            for node in nodes:
                node.destroy_node()
            raise StartupError(f'{spec.name}: {e}') from None
    return nodes


def main(args: list[str] | None = None) -> None:
    raise SystemExit(run_node(build_vehicle, args))


if __name__ == '__main__':
    main()
