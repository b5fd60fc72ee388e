from glob import glob

from setuptools import find_packages, setup

package_name = 'experiment_manager'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/sweeps', glob('config/sweeps/*.yaml')),
        # ros2 launch experiment_manager trial.launch.py (controller..., sim...)
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
        # what to look at: rviz2 -d .../rviz/swarm.rviz; Foxglove's layout to import
        ('share/' + package_name + '/rviz', glob('rviz/*.rviz')),
        ('share/' + package_name + '/foxglove', glob('foxglove/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    # colcon test runs the package's tests with pytest (test/, as ament packages)
    extras_require={'test': ['pytest']},
    maintainer='Swarm chain-formation team',
    maintainer_email='swarm@example.org',
    description='Trials, recording, scoring, sweeps and plots.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'experiment = experiment_manager.cli:main',
            'recorder = experiment_manager.recorder_node:main',
        ],
    },
)
