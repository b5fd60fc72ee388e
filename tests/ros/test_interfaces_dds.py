"""Every custom message type round-trips between two separate processes over Fast DDS."""

import math
import sys

import numpy as np

from helpers.ros_required import import_rclpy
rclpy = import_rclpy()
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy  # noqa: E402
import swarm_interfaces.msg as msgs  # noqa: E402

from helpers.ros_process import REPO, start, stop, wait_for  # noqa: E402

QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)


def _header(msg, sec=12, nanosec=345):
    msg.header.stamp.sec = sec
    msg.header.stamp.nanosec = nanosec
    msg.header.frame_id = 'sbot_3/base_link'
    return msg


def f32(values):
    """float32 fields come back rounded to float32: send values that already are."""
    return np.asarray(values, dtype=np.float32).tolist()


def sample_messages() -> dict:
    scan = _header(msgs.CameraScan(step=41, angle_min=0.0, angle_increment=f32(2 * math.pi / 360),
                                   range_max=0.5))
    scan.ranges = f32([0.25 + 0.001 * k if k % 7 else math.inf for k in range(360)])
    scan.colours = [k % 7 for k in range(360)]
    prox = _header(msgs.Proximity(step=41))
    prox.angles = f32([2 * math.pi * j / 16 for j in range(16)])
    prox.activations = f32([j / 15 for j in range(16)])
    swarm = _header(msgs.SwarmState(step=7, has_prey=True))
    swarm.robots = [msgs.RobotState(name=f'sbot_{i}', x=0.1 * i, y=-0.2 * i, yaw=0.3 * i,
                                    colour=i % 5, fault=i == 2) for i in range(4)]
    swarm.nest.x, swarm.prey.x, swarm.prey.y = 0.0, 1.8, -0.25
    return {
        'LedColour': _header(msgs.LedColour(step=3, colour=msgs.LedColour.GREEN)),
        'CameraScan': scan,
        'Proximity': prox,
        'WheelSpeeds': _header(msgs.WheelSpeeds(step=41, left=f32(0.075), right=f32(-0.0375))),
        'ControllerStatus': _header(msgs.ControllerStatus(
            step=9, state=msgs.ControllerStatus.CHAIN_MEMBER_LAST,
            colour=msgs.LedColour.RED, input_ok=False, fault='stale input')),
        'RobotState': msgs.RobotState(name='sbot_9', x=1.5, y=-2.5, yaw=3.0, colour=4),
        'SwarmState': swarm,
    }


def test_every_custom_type_round_trips_between_processes(ros_domain, tmp_path):
    echo = start([sys.executable, REPO / 'tests' / 'helpers' / 'echo_node.py'],
                 log_path=tmp_path / 'echo.log')
    rclpy.init()
    node = rclpy.create_node('round_trip')
    try:
        sent = sample_messages()
        received = {}
        pubs = {}
        for name, msg in sent.items():
            cls = type(msg)
            node.create_subscription(cls, f'echo_out/{name}',
                                     lambda m, n=name: received.setdefault(n, m), QOS)
            pubs[name] = node.create_publisher(cls, f'echo_in/{name}', QOS)

        def spin(t):
            rclpy.spin_once(node, timeout_sec=t)

        assert wait_for(lambda: all(p.get_subscription_count() for p in pubs.values()), 30, spin)
        for name, msg in sent.items():
            pubs[name].publish(msg)
        assert wait_for(lambda: len(received) == len(sent), 20, spin), \
            f'missing echoes: {set(sent) - set(received)}; ' \
            f'log: {(tmp_path / "echo.log").read_text()}'
        for name, msg in sent.items():
            assert received[name] == msg, name
        # A field-level spot check, so equality cannot hold for two empty messages.
        assert list(received['CameraScan'].colours)[:8] == [0, 1, 2, 3, 4, 5, 6, 0]
        assert math.isinf(received['CameraScan'].ranges[0])
        assert received['SwarmState'].robots[2].fault is True
        assert received['ControllerStatus'].fault == 'stale input'
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
        code = stop(echo)
    # The echo process ends cleanly on Ctrl-C (not killed after stop's timeout: -9).
    assert code == 0, (tmp_path / 'echo.log').read_text()
