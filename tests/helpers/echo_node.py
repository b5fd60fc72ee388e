"""A separate process that echoes every custom message type: echo_in/<Type> -> echo_out/<Type>.

Used by the DDS round-trip test, so each type crosses the wire twice between two processes.
"""

import sys

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy, DurabilityPolicy
import swarm_interfaces.msg as msgs

TYPES = ['LedColour', 'CameraScan', 'Proximity', 'WheelSpeeds', 'ControllerStatus',
         'RobotState', 'SwarmState']
QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                 durability=DurabilityPolicy.TRANSIENT_LOCAL)


def main() -> None:
    rclpy.init()
    node = rclpy.create_node('echo')
    keep = []
    for name in TYPES:
        cls = getattr(msgs, name)
        pub = node.create_publisher(cls, f'echo_out/{name}', QOS)
        keep.append(node.create_subscription(cls, f'echo_in/{name}',
                                             lambda m, p=pub: p.publish(m), QOS))
    print('echo ready', flush=True)
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, rclpy.executors.ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
