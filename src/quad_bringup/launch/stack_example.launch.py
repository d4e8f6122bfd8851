"""A stack around the cascade, wired as a user would wire theirs (docs/lifecycle.md):

    ros2 launch quad_bringup stack_example.launch.py [namespace:=uav1]

- the cascade of cascade.launch.py with managed nodes (lifecycle:=true), the outer loop
  following a planner (reference:=topic), the attitude loop event-triggered;
- a stand-in planner (quad_cascade's example_planner) that sends a path once the vehicle flies;
- a stand-in lifecycle manager (quad_cascade's lifecycle_manager) that configures and then
  activates plant, attitude and position loops, in that order.

Replace the stand-ins by your planner and manager: the cascade's side does not change. The
arguments of the included cascade launch are quad_cascade.nodes.STACK_CASCADE_ARGUMENTS.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description() -> LaunchDescription:
    from quad_cascade.nodes import STACK_CASCADE_ARGUMENTS, STACK_NODES

    namespace = LaunchConfiguration('namespace')
    cascade = os.path.join(get_package_share_directory('quad_bringup'), 'launch', 'cascade.launch.py')
    arguments = {**STACK_CASCADE_ARGUMENTS, 'namespace': namespace}
    stand_ins = [
        Node(package=spec.package, executable=spec.executable, name=spec.name, namespace=namespace, output='screen')
        for spec in STACK_NODES
    ]
    return LaunchDescription(
        [
            DeclareLaunchArgument('namespace', default_value='', description='namespace of the vehicle and its stack'),
            IncludeLaunchDescription(PythonLaunchDescriptionSource(cascade), launch_arguments=arguments.items()),
            *stand_ins,
        ]
    )
