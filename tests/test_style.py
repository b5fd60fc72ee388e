"""The code follows ament's flake8 rules (PEP 8, 99-column lines; config in .flake8)."""

import subprocess
import sys

import pytest

from helpers.ros_process import REPO

PATHS = ['src', 'sbot_sim', 'sbot_controller', 'experiment_manager', 'tests', 'bench', 'tools']


@pytest.mark.slow
def test_flake8_is_clean():
    out = subprocess.run([sys.executable, '-m', 'flake8', *PATHS], cwd=REPO,
                         capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout + out.stderr
