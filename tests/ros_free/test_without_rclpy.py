"""The protocol and launch-layer modules load where rclpy cannot: they need no ROS to be used
or tested."""

import subprocess
import sys

import pytest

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
