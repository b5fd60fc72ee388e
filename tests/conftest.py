"""Suite-wide set-up: every test's ROS traffic stays on loopback, in a domain of its own.

ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST is set before anything imports rclpy, and every test
leases a ROS domain id that no other test (or concurrent trial) holds, so tests never hear each
other or anything else (docs/design.md#discovery).
"""

import os
from pathlib import Path
import signal
import sys

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'src'))
sys.path.insert(0, str(REPO / 'tests'))

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.pop('ROS_STATIC_PEERS', None)
os.environ.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')

from experiment_manager.ros_domain import lease_domain  # noqa: E402
from experiment_manager.shm_cleanup import remove_zombie_segments  # noqa: E402

# A suite started from a background job (`cmd &` in a script, nohup) inherits SIGINT ignored,
# and so would every process it starts; the tests of Ctrl-C need it as a terminal gives it.
# (That an ignored SIGINT stays ignored is itself tested, by setting it so.)
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)

remove_zombie_segments()   # what killed Fast DDS processes left could hang this run's nodes

_session_lease = lease_domain()
os.environ['ROS_DOMAIN_ID'] = str(_session_lease.domain_id)


#: Folders of tests that all need ROS (rclpy, nodes, the built workspace): marked `ros` here.
#: Elsewhere a test that needs ROS is marked in its module; `-m "not ros"` runs the rest.
ROS_FOLDERS = ('ros', 'trials')
TESTS = REPO / 'tests'


def pytest_configure(config) -> None:
    config.addinivalue_line('markers', 'ros: needs the built workspace and rclpy')
    config.addinivalue_line('markers', 'slow: takes more than a few seconds')


def pytest_collection_modifyitems(config, items) -> None:
    for item in items:
        path = Path(str(item.fspath))
        if path.is_relative_to(TESTS) and path.relative_to(TESTS).parts[0] in ROS_FOLDERS:
            item.add_marker(pytest.mark.ros)


@pytest.fixture
def ros_domain(monkeypatch):
    """A ROS domain id of this test's own, set in the environment of what the test starts."""
    with lease_domain() as lease:
        monkeypatch.setenv('ROS_DOMAIN_ID', str(lease.domain_id))
        yield lease.domain_id


@pytest.fixture
def ros_ctx(ros_domain):
    """A fresh rclpy context in this test's own domain, shut down afterwards."""
    import rclpy
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        ctx.try_shutdown()


@pytest.fixture
def repo() -> Path:
    return REPO
