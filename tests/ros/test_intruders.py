"""Intruders on a robot's command topics: the sim and the recorder flag every publisher that
is not the robot's controller, and the bag keeps the record (command_watch.py)."""

import json

import pytest

from helpers.ros_required import import_rclpy
rclpy = import_rclpy()
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import QoSProfile, ReliabilityPolicy  # noqa: E402
from std_msgs.msg import String  # noqa: E402
from swarm_interfaces.msg import WheelSpeeds  # noqa: E402

from helpers.ros_process import executable, start, stop_cleanly, wait_for  # noqa: E402
from sbot_core.bags.reader import iter_messages  # noqa: E402

pytestmark = pytest.mark.ros
RELIABLE = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


def test_sim_and_recorder_flag_a_publisher_that_is_not_the_controller(ros_ctx, tmp_path):
    sim_log, rec_log = tmp_path / 'sim.log', tmp_path / 'rec.log'
    sim = start([executable('sbot_sim', 'sim'), '--ros-args', '-p', 'robot_count:=2',
                 '-p', 'lockstep:=false', '-p', 'real_time_factor:=5.0'], log_path=sim_log)
    bag = tmp_path / 'bag'
    recorder = start([executable('experiment_manager', 'recorder'), '--ros-args',
                      '-p', f'bag:={bag}', '-p', 'robot_count:=2'], log_path=rec_log)
    executor = SingleThreadedExecutor(context=ros_ctx)
    own = rclpy.create_node('controller', namespace='/sbot_0', context=ros_ctx)
    injector = rclpy.create_node('injector', context=ros_ctx)
    seen = []
    for node in (own, injector):
        executor.add_node(node)
    own.create_subscription(String, '/sim/intruders', lambda m: seen.append(m.data), RELIABLE)
    own.create_publisher(WheelSpeeds, 'wheel_speeds', RELIABLE)
    try:
        spin = lambda t: executor.spin_once(timeout_sec=t)   # noqa: E731
        assert wait_for(lambda: own.count_subscribers('/sbot_0/wheel_speeds') >= 2, 30, spin)
        wait_for(lambda: False, 1.5, spin)                    # the sim sees the controller
        assert seen == [], seen                               # the controller is no intruder
        bad = injector.create_publisher(WheelSpeeds, '/sbot_0/wheel_speeds', RELIABLE)
        bad.publish(WheelSpeeds(left=0.07, right=-0.07))
        assert wait_for(lambda: seen, 20, spin), sim_log.read_text()
        report = json.loads(seen[0])
        assert (report['topic'], report['node'], report['namespace']) == \
            ('/sbot_0/wheel_speeds', 'injector', '/')
        assert 'is not /sbot_0/controller' in report['reason']
        assert wait_for(lambda: 'intruder on /sbot_0/wheel_speeds' in rec_log.read_text(), 20,
                        spin), rec_log.read_text()
    finally:
        stop_cleanly(recorder, rec_log)
        stop_cleanly(sim, sim_log)
        executor.shutdown()
        for node in (own, injector):
            node.destroy_node()
    records: dict[str, list] = {}
    for topic, _, message in iter_messages(bag, ['/sim/intruders', '/recorder/intruders']):
        records.setdefault(topic, []).append(json.loads(message.data))
    assert [r['node'] for r in records['/sim/intruders']] == ['injector']
    assert [r['node'] for r in records['/recorder/intruders']] == ['injector']
