"""Launch the three quad-cascade nodes on a normal ROS 2 Jazzy install.

    ros2 launch quad_bringup cascade.launch.py                      # demo scenario, periodic
    ros2 launch quad_bringup cascade.launch.py mode:=event namespace:=uav1
    ros2 launch quad_bringup cascade.launch.py params_file:=/path/to/my_params.yaml
    ros2 launch quad_bringup cascade.launch.py sync:=true    # synchronous simulated time

The parameter files in share/quad_bringup/config are ``./quad params --scenario demo --mode M``.
Before anything starts, a flight whose attitude heartbeat is not shorter than the plant's
command timeout is refused with one line (docs/failsafes.md).
(This workspace's own runner, ``./quad fly``, starts the same executables without launch,
which is not on PyPI.)
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration, PythonExpression
from launch_ros.actions import Node


def refuse_a_flight_that_cuts_its_motors(context):
    from quad_bringup.launch_checks import check_params_file

    check_params_file(LaunchConfiguration('params_file').perform(context), LaunchConfiguration('mode').perform(context))
    return []


def generate_launch_description() -> LaunchDescription:
    config = os.path.join(get_package_share_directory('quad_bringup'), 'config')
    mode = LaunchConfiguration('mode')
    params_file = LaunchConfiguration('params_file')
    namespace = LaunchConfiguration('namespace')
    use_sim_time = LaunchConfiguration('use_sim_time')
    sync = LaunchConfiguration('sync')
    default_params = PythonExpression(["'", config, "/demo_' + '", mode, "' + '.yaml'"])
    on_sync = PythonExpression(["'", sync, "'.lower() == 'true'"])
    sim_time = PythonExpression(["'", use_sim_time, "'.lower() == 'true' or '", sync, "'.lower() == 'true'"])
    common = [params_file, {'use_sim_time': sim_time, 'sync': on_sync}]
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                'mode',
                default_value='periodic',
                choices=['periodic', 'event'],
                description='attitude-loop transmissions: every sample or on events',
            ),
            DeclareLaunchArgument(
                'params_file', default_value=default_params, description='ROS 2 parameter file for the three nodes'
            ),
            DeclareLaunchArgument('namespace', default_value='', description='namespace of the vehicle'),
            DeclareLaunchArgument(
                'use_sim_time', default_value='false', description='run on /clock published by the plant'
            ),
            DeclareLaunchArgument(
                'sync',
                default_value='false',
                choices=['true', 'false'],
                description='synchronous simulated time: the plant advances when every loop finished its instant',
            ),
            OpaqueFunction(function=refuse_a_flight_that_cuts_its_motors),
            Node(
                package='quad_plant',
                executable='plant',
                name='plant',
                namespace=namespace,
                parameters=common,
                output='screen',
            ),
            Node(
                package='quad_position_ctl',
                executable='position_controller',
                name='position_controller',
                namespace=namespace,
                parameters=common,
                output='screen',
            ),
            Node(
                package='quad_attitude_ctl',
                executable='attitude_controller',
                name='attitude_controller',
                namespace=namespace,
                parameters=common + [{'mode': mode}],
                output='screen',
            ),
        ]
    )
