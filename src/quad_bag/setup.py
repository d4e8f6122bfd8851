from setuptools import find_packages, setup

package_name = 'quad_bag'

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
        'rosbag2-compatible MCAP bags for quad-cascade: the bag library, flight reports from bags, '
        'the recorder and player nodes, replay of a bag through the inner loop, the quad bag and '
        'quad replay commands.'
    ),
    license='Apache-2.0',
    # The nodes are scripts (docs/reliability.md, quiet start-up), not console-script entry points.
    scripts=['scripts/recorder', 'scripts/player'],
    entry_points={
        'quad_lab.commands': ['bag = quad_bag.cli.bag', 'replay = quad_bag.cli.replay'],
    },
)
