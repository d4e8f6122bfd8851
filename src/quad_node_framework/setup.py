from setuptools import find_packages, setup

package_name = 'quad_node_framework'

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
        'The rclpy node framework every quad-cascade node is built on: the parameter bridge from '
        'core schemas, live parameters, the node base, run_node and its clean shutdown.'
    ),
    license='Apache-2.0',
    entry_points={},
)
