import os
from glob import glob

from setuptools import setup

package_name = 'quad_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=[],  # launch and config only
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        (os.path.join('share', package_name, 'launch'), glob('launch/*.launch.py') + glob('launch/*.launch.xml')),
        (os.path.join('share', package_name, 'config'), glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    tests_require=['pytest'],
    maintainer='quad-cascade maintainers',
    maintainer_email='dev@quad-cascade.local',
    description='Launch files and parameter files of quad-cascade.',
    license='Apache-2.0',
)
