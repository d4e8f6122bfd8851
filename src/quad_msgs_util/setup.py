from setuptools import find_packages, setup

package_name = 'quad_msgs_util'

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
    description='Topic names, QoS profiles, message conversions and the Odometry and setpoint codecs.',
    license='Apache-2.0',
)
