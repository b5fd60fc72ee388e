from glob import glob

from setuptools import find_packages, setup

package_name = 'sbot_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    # colcon test runs the package's tests with pytest (test/, as ament packages)
    extras_require={'test': ['pytest']},
    maintainer='Swarm chain-formation team',
    maintainer_email='swarm@example.org',
    description='pybullet s-bot swarm simulator node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim = sbot_sim.sim_node:main',
        ],
    },
)
