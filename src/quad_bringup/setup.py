import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'quad_bringup'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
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
    description='Composition root of quad-cascade: scenarios, lockstep, Monte Carlo, graph runner, launch, quad CLI.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': ['quad = quad_bringup.cli:main', 'vehicle = quad_bringup.vehicle:main'],
    },
)
