"""One side of a discovery check: `pub` or `sub` on /discovery_probe; exit 0 once matched.

Exits 3 if nothing matched within the given seconds.
"""

import sys
import time

import rclpy
from std_msgs.msg import String


def main() -> int:
    role, timeout_s = sys.argv[1], float(sys.argv[2])
    rclpy.init()
    node = rclpy.create_node(f'discovery_{role}')
    try:
        if role == 'pub':
            endpoint = node.create_publisher(String, 'discovery_probe', 10)
            count = endpoint.get_subscription_count
        else:
            endpoint = node.create_subscription(String, 'discovery_probe', lambda m: None, 10)
            count = endpoint.get_publisher_count
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if count() > 0:
                print('matched', flush=True)
                time.sleep(1.0)   # stay long enough for the other side to match too
                return 0
            rclpy.spin_once(node, timeout_sec=0.1)
        return 3
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
