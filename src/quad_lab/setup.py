from setuptools import find_packages, setup

package_name = 'quad_lab'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools', 'numpy', 'pyyaml', 'tqdm'],
    extras_require={'dask': ['dask', 'distributed'], 'plots': ['matplotlib']},
    zip_safe=True,
    tests_require=['pytest'],
    maintainer='quad-cascade maintainers',
    maintainer_email='dev@quad-cascade.local',
    description=(
        'ROS-free experiment platform of quad-cascade: scenarios, the lockstep simulator, Monte '
        'Carlo, sweeps and tuning, reproduction of the papers, the parameter-file writer and the '
        'quad command line.'
    ),
    license='Apache-2.0',
    entry_points={'console_scripts': ['quad = quad_lab.cli:main']},
)
