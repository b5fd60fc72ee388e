"""`experiment check-driver --namespace /sbot_3`: does a running driver keep the controller's
contract? It listens to the robot's camera_scan and proximity (and, when a controller runs,
its wheel_speeds) for --duration seconds, checks what came (driver_check.py) and prints every
check with its figures; exit 0 when all pass, 1 otherwise.

    experiment check-driver --namespace /sbot_3 --duration 10
    experiment check-driver --namespace /sbot_3 --json
"""

import argparse
import json
import sys
import time

from experiment_manager.driver_check import Answer, check, Observation, Reading, report, Scan


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def observe(namespace: str, duration: float) -> Observation:
    """Subscribe in `namespace` and collect for `duration` seconds (wall time)."""
    import rclpy
    from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
    from swarm_interfaces.msg import CameraScan, Proximity, WheelSpeeds
    rclpy.init(args=None)
    node = rclpy.create_node('driver_check', namespace=namespace)
    obs = Observation(duration)
    try:
        node.create_subscription(CameraScan, 'camera_scan', lambda m: obs.scans.append(Scan(
            time.monotonic(), _stamp(m.header), m.header.frame_id, int(m.step),
            float(m.angle_min), float(m.angle_increment), float(m.range_max),
            list(m.ranges), list(m.colours))), qos_profile_sensor_data)
        node.create_subscription(Proximity, 'proximity', lambda m: obs.proximity.append(Reading(
            time.monotonic(), _stamp(m.header), m.header.frame_id, int(m.step),
            list(m.angles), list(m.activations))), qos_profile_sensor_data)
        node.create_subscription(WheelSpeeds, 'wheel_speeds', lambda m: obs.answers.append(
            Answer(time.monotonic(), _stamp(m.header), int(m.step), float(m.left),
                   float(m.right))),
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
        end = time.monotonic() + duration
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return obs


def main(args: argparse.Namespace) -> int:
    if args.duration <= 0:
        print('experiment check-driver: --duration must be > 0 s', file=sys.stderr)
        return 2
    namespace = args.namespace if args.namespace.startswith('/') else '/' + args.namespace
    checks = check(observe(namespace, args.duration))
    if args.json:
        print(json.dumps({'namespace': namespace, 'ok': all(c.ok for c in checks),
                          'checks': [c.__dict__ for c in checks]}))
    else:
        print(f'{namespace}: {sum(c.ok for c in checks)} of {len(checks)} checks pass')
        print(report(checks))
    return 0 if all(c.ok for c in checks) else 1
