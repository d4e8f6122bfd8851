from setuptools import find_packages, setup

package_name = 'quad_plant'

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
    description='6-DOF quadrotor rigid-body simulator (pure numpy core) and its ROS 2 plant node.',
    license='Apache-2.0',
    # The node is a script (docs/reliability.md, quiet start-up), not a console-script entry point.
    scripts=['scripts/plant'],
)
