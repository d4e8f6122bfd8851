from setuptools import find_packages, setup

package_name = 'quad_runner'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    tests_require=['pytest'],
    maintainer='quad-cascade maintainers',
    maintainer_email='dev@quad-cascade.local',
    description=(
        'The graph runner of quad-cascade: starts the nodes as processes on their own ROS domain, '
        'monitors and reports a flight (quad fly, quad demo), fleets, and the parameter tables read '
        'from running nodes (quad describe).'
    ),
    license='Apache-2.0',
    entry_points={
        'quad_lab.commands': [
            'fly = quad_runner.cli.fly',
            'demo = quad_runner.cli.demo',
            'describe = quad_runner.cli.describe',
        ]
    },
)
