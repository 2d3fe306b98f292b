"""Installs excavator_checker: modules, the trajectory_checker executable and the ament marker."""

from setuptools import find_packages, setup

PACKAGE = 'excavator_checker'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
    ],
    install_requires=['setuptools'],
    extras_require={'test': ['pytest']},
    zip_safe=True,
    maintainer='Excavator stack maintainers',
    maintainer_email='maintainers@excavator-stack.invalid',
    description='CheckTrajectory: feasibility and shortest duration of planned trajectories.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'trajectory_checker = excavator_checker.node:main',
        ],
    },
)
