"""A foreign node that commands robot 0: `injector` publishes WheelSpeeds on
/sbot_0/wheel_speeds for a while, in whatever ROS domain its environment names.

    python tests/helpers/injector.py SECONDS

It stops after SECONDS or at SIGTERM/SIGINT, whichever comes first, and exits 0.

What a hostile (or careless) process of the same host can do once it knows a trial's domain.
"""

import signal
import sys
import time

import rclpy
from rclpy.qos import QoSProfile, ReliabilityPolicy
from swarm_interfaces.msg import WheelSpeeds


def main() -> int:
    seconds = float(sys.argv[1]) if len(sys.argv) > 1 else 3.0
    stop = []
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stop.append(True))
    rclpy.init(signal_handler_options=rclpy.signals.SignalHandlerOptions.NO)
    node = rclpy.create_node('injector')
    pub = node.create_publisher(WheelSpeeds, '/sbot_0/wheel_speeds',
                                QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    print('injecting', flush=True)
    end = time.monotonic() + seconds
    try:
        while time.monotonic() < end and not stop:
            pub.publish(WheelSpeeds(left=0.07, right=-0.07))
            rclpy.spin_once(node, timeout_sec=0.05)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
