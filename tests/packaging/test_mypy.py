"""The type hints hold: mypy over the core (src/) and the three rclpy packages.

The settings are the repository's mypy.ini (run `python -m mypy` in the repository root for
the same check). The messages are type-checked from the generated Python of swarm_interfaces
in install/, so this needs the built workspace.
"""

from pathlib import Path
import subprocess
import sys

import pytest

REPO = Path(__file__).resolve().parents[2]
INTERFACES = REPO / 'install/swarm_interfaces/lib/python3.11/site-packages/swarm_interfaces'

pytestmark = [pytest.mark.ros, pytest.mark.slow]


def test_mypy_finds_no_error_in_the_core_and_the_packages():
    assert INTERFACES.is_dir(), 'the workspace is not built: run make setup'
    done = subprocess.run([sys.executable, '-m', 'mypy'], cwd=REPO, capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    assert 'Success: no issues found' in done.stdout
