"""Placeholder until the node is filled: starts, logs that it is ready, spins."""

import rclpy


def main(args=None) -> None:
    rclpy.init(args=args)
    node = rclpy.create_node('sim')
    node.get_logger().info('ready')
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
