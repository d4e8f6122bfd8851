"""Launch the three quad-cascade nodes on a normal ROS 2 Jazzy install.

    ros2 launch quad_bringup cascade.launch.py                      # demo scenario, periodic
    ros2 launch quad_bringup cascade.launch.py mode:=event namespace:=uav1
    ros2 launch quad_bringup cascade.launch.py scenario:=paper003 mode:=event sync:=true
    ros2 launch quad_bringup cascade.launch.py mode:=event record:=true bag:=flight1
    ros2 launch quad_bringup cascade.launch.py params_file:=/path/to/my_params.yaml
    ros2 launch quad_bringup cascade.launch.py lifecycle:=true reference:=topic

The parameter files in share/quad_bringup/config are ``./quad params --scenario S --mode M``
for every shipped scenario; ``scenario:=S`` picks one (the 1 kHz paper scenarios want
``sync:=true``). ``record:=true`` starts the recorder beside the nodes, into ``bag:=DIR``;
``vehicles:=N`` starts N cascades under /uav1.. (wall clock), ``spacing:=M`` m apart.
``dds_transport:=udp`` (the default) runs Fast DDS on UDPv4 only, as ``./quad fly`` does: its
shared memory makes publishers wait when a subscriber dies (docs/reliability.md).
``lifecycle:=true`` starts managed nodes, unconfigured until a lifecycle manager configures and
activates them (docs/lifecycle.md; stack_example.launch.py brings one); ``reference:=NAME``
replaces the file's outer-loop reference (``topic``: follow a planner).
cascade.launch.xml is the same launch in XML.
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


def cascades(context):
    """The nodes of every vehicle (and the recorder), once the parameter file has passed the
    heartbeat check; vehicle k of vehicles:=N runs under <namespace>/uav<k>, spacing:=M m apart."""
    from quad_cascade.launch_checks import check_lifecycle, check_params_file, dds_environment

    def arg(name):
        return LaunchConfiguration(name).perform(context)

    params_file, mode = arg('params_file'), arg('mode')
    check_params_file(params_file, mode)
    count, base = int(arg('vehicles')), arg('namespace').strip('/')
    sync = arg('sync').lower() == 'true'
    sim_time = sync or arg('use_sim_time').lower() == 'true'
    lifecycle = arg('lifecycle').lower() == 'true'
    check_lifecycle(lifecycle, sync)
    if count > 1 and sim_time:
        raise RuntimeError('vehicles:=N above 1 flies on the wall clock (each plant would publish /clock)')
    env = dds_environment(arg('dds_transport'), os.environ)
    common = [params_file, {'use_sim_time': sim_time, 'sync': sync, 'lifecycle': lifecycle}]
    actions = []
    for k in range(count):
        ns = base if count == 1 else f'{base}/uav{k + 1}'.strip('/')
        actions += vehicle_nodes(arg, k, ns, common, env)
    if arg('record').lower() == 'true':
        actions.append(recorder_node(arg('bag'), base, sim_time, env))
    return actions


def vehicle_nodes(arg, k, ns, common, env):
    """The cascade of vehicle k under ns: the shared parameters, then the vehicle's own (its place
    in the fleet, the heartbeat the attitude loop needs, the mode and reference arguments)."""
    from quad_cascade.launch_checks import attitude_overrides, fleet_overrides
    from quad_cascade.nodes import CASCADE

    params_file = arg('params_file')
    apart = fleet_overrides(params_file, k, float(arg('spacing')))
    attitude = {**apart.get('attitude_controller', {}), **attitude_overrides(params_file), 'mode': arg('mode')}
    position = {
        **apart.get('position_controller', {}),
        **({'reference': arg('reference')} if arg('reference') else {}),
    }
    per_node = {**apart, 'attitude_controller': attitude, 'position_controller': position}
    return [
        Node(
            package=spec.package,
            executable=spec.executable,
            name=spec.name,
            namespace=ns,
            parameters=common + [per_node.get(spec.name, {})],
            output='screen',
            additional_env=env,
        )
        for spec in CASCADE
    ]


def recorder_node(bag, namespace, sim_time, env):
    """The bag recorder of the whole launch, on the launch's clock."""
    from quad_cascade.nodes import RECORDER

    return Node(
        package=RECORDER.package,
        executable=RECORDER.executable,
        name=RECORDER.name,
        namespace=namespace,
        parameters=[{'output': bag, 'use_sim_time': sim_time}],
        output='screen',
        additional_env=env,
    )


def generate_launch_description() -> LaunchDescription:
    config = os.path.join(get_package_share_directory('quad_bringup'), 'config')
    mode = LaunchConfiguration('mode')
    scenario = LaunchConfiguration('scenario')
    default_params = PythonExpression(["'", config, "/' + '", scenario, "' + '_' + '", mode, "' + '.yaml'"])
    return LaunchDescription(
        [
            DeclareLaunchArgument(
                'mode',
                default_value='periodic',
                choices=['periodic', 'event'],
                description='attitude-loop transmissions: every sample or on events',
            ),
            DeclareLaunchArgument(
                'scenario', default_value='demo', description='shipped scenario whose parameter file to use'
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
            DeclareLaunchArgument(
                'vehicles', default_value='1', description='how many cascades, under <namespace>/uav1.. when above 1'
            ),
            DeclareLaunchArgument('spacing', default_value='2.0', description='metres between vehicles along x'),
            DeclareLaunchArgument(
                'record', default_value='false', choices=['true', 'false'], description='start the recorder too'
            ),
            DeclareLaunchArgument(
                'bag', default_value='', description='bag folder for record:=true (default: bag_<date>_<time>)'
            ),
            DeclareLaunchArgument(
                'lifecycle',
                default_value='false',
                choices=['true', 'false'],
                description='managed nodes: unconfigured until a lifecycle manager configures and activates them',
            ),
            DeclareLaunchArgument(
                'reference',
                default_value='',
                description="outer-loop reference instead of the file's (topic: follow a planner's path or goal)",
            ),
            DeclareLaunchArgument(
                'dds_transport',
                default_value='udp',
                choices=['udp', 'default'],
                description='udp: Fast DDS on UDPv4 only (a killed node stalls no publisher); default: its own choice',
            ),
            OpaqueFunction(function=cascades),
        ]
    )
