"""The protocol and launch-layer modules load where rclpy cannot: they need no ROS to be used
or tested."""

import subprocess
import sys

import pytest

from helpers.ros_process import REPO

MODULES = ['experiment_manager.graph', 'experiment_manager.graph.processes',
           'experiment_manager.graph.startup', 'experiment_manager.graph.run',
           'experiment_manager.graph.launch_table',
           'sbot_sim.lockstep', 'sbot_controller.pairing']


@pytest.mark.parametrize('module', MODULES)
def test_imports_without_rclpy(module):
    # None in sys.modules makes every `import rclpy` (and of its submodules) fail.
    code = ('import sys\n'
            "sys.modules['rclpy'] = None\n"
            f'import {module}\n'
            "assert not any(m.startswith('rclpy') and sys.modules[m] for m in sys.modules)\n")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stderr


def test_core_library_imports_without_rclpy():
    """The ROS-free core must not need rclpy: import every module with rclpy made unimportable."""
    code = (
        'import sys, pkgutil, importlib\n'
        "for name in ('rclpy', 'rosidl_runtime_py', 'swarm_interfaces'):\n"
        '    sys.modules[name] = None\n'
        'import sbot_core\n'
        'mods = [m.name for m in pkgutil.iter_modules(sbot_core.__path__)]\n'
        'for m in mods:\n'
        "    importlib.import_module('sbot_core.' + m)\n"
        "print(len(mods))\n")
    env_path = str(REPO / 'src')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=60, env={'PYTHONPATH': env_path, 'PATH': '/usr/bin:/bin'})
    assert out.returncode == 0, out.stderr
    assert int(out.stdout) >= 5
