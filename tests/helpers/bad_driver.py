"""A driver that breaks the contract in every way check-driver knows (for its test): 180 bearings
1 'degree' apart, ranges in centimetres, no frame, zero stamps, 8 proximity sensors, a step in
the scans but 0 in the proximity, at 3 Hz."""

import math
import sys
import time

import rclpy
from rclpy.qos import qos_profile_sensor_data
from swarm_interfaces.msg import CameraScan, Proximity


def main() -> None:
    rclpy.init()
    node = rclpy.create_node('bad_driver', namespace=sys.argv[1])
    scans = node.create_publisher(CameraScan, 'camera_scan', qos_profile_sensor_data)
    proximity = node.create_publisher(Proximity, 'proximity', qos_profile_sensor_data)
    step = 1
    try:
        while True:
            scans.publish(CameraScan(step=step, angle_min=0.0, angle_increment=1.0,
                                     range_max=50.0, ranges=[30.0] * 180, colours=[1] * 180))
            proximity.publish(Proximity(step=0, angles=[k * math.pi / 4 for k in range(8)],
                                        activations=[0.0] * 8))
            step += 1
            time.sleep(1 / 3)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
