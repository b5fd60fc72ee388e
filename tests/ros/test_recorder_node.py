"""The `recorder` node in its own process: it reports its recorded topics still without a
matched publisher, so a trial starts only once step 0 of every topic will reach the bag."""

import signal

import pytest

from helpers.ros_required import import_rclpy
rclpy = import_rclpy()
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import UInt64  # noqa: E402

from experiment_manager.recorder_node import OPTIONAL_TOPICS, trial_topics  # noqa: E402
from helpers.ros_process import executable, start, stop, stop_cleanly, wait_for  # noqa: E402,E501

pytestmark = pytest.mark.ros

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


class RecorderProbe:
    """Follows /recorder/unmatched and publishes recorded topics on demand."""

    def __init__(self, ctx):
        self.node = rclpy.create_node('recorder_probe', context=ctx)
        self.executor = SingleThreadedExecutor(context=ctx)
        self.executor.add_node(self.node)
        self.reports = []
        self.node.create_subscription(UInt64, '/recorder/unmatched',
                                      lambda m: self.reports.append(m.data), RELIABLE)

    def spin(self, t: float) -> None:
        self.executor.spin_once(timeout_sec=t)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


def test_unmatched_topics_are_reported_until_every_publisher_matched(ros_ctx, tmp_path):
    log = tmp_path / 'recorder.log'
    proc = start([executable('experiment_manager', 'recorder'), '--ros-args',
                  '-p', f'bag:={tmp_path / "bag"}', '-p', 'robot_count:=2'], log_path=log)
    probe = RecorderProbe(ros_ctx)
    try:
        topics = trial_topics(2, record_sensors=False)
        counted = [t for t in topics if t not in OPTIONAL_TOPICS]
        assert wait_for(lambda: probe.reports, 30, probe.spin), log.read_text()
        assert probe.reports[-1] == len(counted)
        # Every counted topic published but one: one is left; then all of them: none.
        keep = [probe.node.create_publisher(topics[t][0], t, RELIABLE) for t in counted[:-1]]
        assert wait_for(lambda: probe.reports[-1] == 1, 30, probe.spin), probe.reports[-5:]
        keep.append(probe.node.create_publisher(topics[counted[-1]][0], counted[-1], RELIABLE))
        assert wait_for(lambda: probe.reports[-1] == 0, 30, probe.spin), probe.reports[-5:]
    finally:
        stop_cleanly(proc, log, probe)


def test_sigterm_closes_the_bag(ros_ctx, tmp_path):
    """What the recorder gets when its trial's manager dies: it finishes the bag as on Ctrl-C."""
    log = tmp_path / 'recorder.log'
    bag = tmp_path / 'bag'
    proc = start([executable('experiment_manager', 'recorder'), '--ros-args',
                  '-p', f'bag:={bag}', '-p', 'robot_count:=1'], log_path=log)
    probe = RecorderProbe(ros_ctx)
    try:
        assert wait_for(lambda: probe.reports, 30, probe.spin), log.read_text()
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(30) == 0, log.read_text()
    finally:
        stop(proc)
        probe.close()
    assert (bag / 'metadata.yaml').exists(), log.read_text()
    assert 'bag closed' in log.read_text()
