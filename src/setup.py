"""The ROS-free core, a Python package with three C extensions.

Built by `pip install src` (what a headless Dask worker needs) or by colcon as the ament_python
package `sbot_core` (package.xml): both compile the extensions.
"""

from setuptools import Extension, find_packages, setup

package_name = 'sbot_core'

#: No fused multiply-add: every product and sum rounded as numpy and Python round it
#: (bit-identical to the references the tests compare against).
COMPILE_ARGS = ['-O2', '-ffp-contract=off', '-std=c11', '-Wall', '-Wextra',
                '-Wno-unused-parameter']

HEADERS = ['include/buffer_format.h', 'include/scan_runs.h']
#: The parts of the control step's source, beside the Python modules they transcribe.
CONTROL_PARTS = ['sbot_core/controller/control_behaviours.h',
                 'sbot_core/controller/control_transitions.h',
                 'sbot_core/controller/control_motion.h',
                 'sbot_core/controller/control_readings.h']


def extension(name: str) -> Extension:
    """sbot_core.<package>._<module> from sbot_core/<package>/_<module>.c."""
    depends = HEADERS + (CONTROL_PARTS if name.endswith('._control') else [])
    return Extension(name, [name.replace('.', '/') + '.c'], depends=depends,
                     include_dirs=['include'], extra_compile_args=COMPILE_ARGS)


setup(
    name=package_name,
    version='0.1.0',
    description='ROS-free core of the s-bot chain-formation stack: controller, world, sensors, '
                'scoring, bags, experiments.',
    license='Apache-2.0',
    maintainer='Swarm chain-formation team',
    maintainer_email='swarm@example.org',
    packages=find_packages(include=['sbot_core', 'sbot_core.*']),
    install_requires=['numpy', 'pybullet', 'pyyaml', 'rosbags'],
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    ext_modules=[extension('sbot_core.world._camera'),
                 extension('sbot_core.controller._perception'),
                 extension('sbot_core.controller._control')],
    zip_safe=False,
    # colcon test runs the package's tests with pytest (test/, as ament packages)
    extras_require={'test': ['pytest']},
)
