"""rclpy for the tests that need it.

Where no workspace was built (no install/) the ROS tests are skipped; where one was, rclpy
must import: a built workspace whose rclpy cannot be imported is a broken set-up, and its ROS
tests fail instead of passing by skipping.
"""

import importlib
from types import ModuleType

import pytest

from helpers.ros_process import INSTALL


def import_rclpy() -> ModuleType:
    if (INSTALL / 'setup.bash').exists():
        try:
            return importlib.import_module('rclpy')
        except ImportError as exc:
            raise ImportError(f'{INSTALL} is built but rclpy does not import ({exc}): '
                              'source scripts/env.sh, or run make setup') from exc
    return pytest.importorskip('rclpy', reason='no ROS workspace built here (make setup)')
