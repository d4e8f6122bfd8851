from setuptools import find_packages, setup

package_name = 'quad_cascade'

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
        "The cascade's composition: the one list of its nodes, the checks a launch runs before they"
        ' start and the one-process vehicle.'
    ),
    license='Apache-2.0',
    # The nodes are scripts (docs/reliability.md, quiet start-up), not a console-script entry point.
    scripts=['scripts/vehicle', 'scripts/lifecycle_manager', 'scripts/example_planner'],
)
