"""`experiment check-driver --namespace /sbot_3`: does a running driver keep the controller's
contract? It listens to the robot's camera_scan and proximity (and, when a controller runs,
its wheel_speeds) for --duration seconds, checks what came (driver_check.py) and prints every
check with its figures; exit 0 when all pass, 1 otherwise. The window opens at the first message
(up to --wait seconds after start): discovering a driver takes seconds on a loaded host, and a
window that opened before that would measure the discovery, not the driver.

    experiment check-driver --namespace /sbot_3 --duration 10
    experiment check-driver --namespace /sbot_3 --json
"""

import argparse
import json
import math
import sys
import time

from experiment_manager.driver_check import Answer, check, Observation, Reading, report, Scan


def _stamp(header) -> float:
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def observe(namespace: str, duration: float, wait: float = 10.0) -> Observation:
    """Subscribe in `namespace`, wait up to `wait` seconds for the first scan or proximity
    reading and collect from then on for `duration` seconds (wall time)."""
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
        first = time.monotonic() + wait
        while time.monotonic() < first and not (obs.scans or obs.proximity):
            rclpy.spin_once(node, timeout_sec=0.05)
        end = time.monotonic() + duration
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return obs


def main(args: argparse.Namespace) -> int:
    if not 0 < args.duration < math.inf:
        print('experiment check-driver: --duration must be > 0 s', file=sys.stderr)
        return 2
    if not 0 <= args.wait < math.inf:
        print('experiment check-driver: --wait must be >= 0 s', file=sys.stderr)
        return 2
    namespace = args.namespace if args.namespace.startswith('/') else '/' + args.namespace
    checks = check(observe(namespace, args.duration, args.wait))
    if args.json:
        print(json.dumps({'namespace': namespace, 'ok': all(c.ok for c in checks),
                          'checks': [c.__dict__ for c in checks]}))
    else:
        print(f'{namespace}: {sum(c.ok for c in checks)} of {len(checks)} checks pass')
        print(report(checks))
    return 0 if all(c.ok for c in checks) else 1
