from setuptools import find_packages, setup

package_name = 'quad_core'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools', 'numpy'],
    zip_safe=True,
    maintainer='quad-cascade maintainers',
    maintainer_email='dev@quad-cascade.local',
    description='ROS-free numpy core of quad-cascade: rotations, state types, parameter schemas, '
    'metrics, vehicles and reusable control blocks.',
    license='Apache-2.0',
    tests_require=['pytest'],
)
