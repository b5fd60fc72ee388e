"""The bare lock-stepped ROS graph: the trial's processes and topics with trivial payloads and
no work, the yardstick of bench_ros_graph.py (target 2, docs/performance.md#ros-graph-trials).

    python bench/baseline_nodes.py sim --robots 10 --steps 1000
    python bench/baseline_nodes.py controller --ns /sbot_3

`sim` publishes /sim/swarm_state (robots without poses), each robot's empty camera_scan and
proximity, waits for every robot's WheelSpeeds and LedColour of the step, publishes /clock:
the lock-step protocol of sbot_sim, minus the world. `controller` answers every scan at once.
"""

import argparse
import sys
import time

from builtin_interfaces.msg import Time
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.qos import qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from swarm_interfaces.msg import CameraScan, ControllerStatus, LedColour, Proximity, RobotState
from swarm_interfaces.msg import SwarmState, WheelSpeeds

RELIABLE = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)


def _stamp(step: int) -> Time:
    ns = step * 100_000_000
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def run_sim(robots: int, steps: int) -> None:
    node = rclpy.create_node('sim')
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    clock = node.create_publisher(Clock, '/clock', 10)
    state = node.create_publisher(SwarmState, '/sim/swarm_state', RELIABLE)
    scans = [node.create_publisher(CameraScan, f'/sbot_{i}/camera_scan', RELIABLE)
             for i in range(robots)]
    proxs = [node.create_publisher(Proximity, f'/sbot_{i}/proximity', RELIABLE)
             for i in range(robots)]
    got = {'wheels': [-1] * robots, 'led': [-1] * robots}
    for i in range(robots):
        node.create_subscription(WheelSpeeds, f'/sbot_{i}/wheel_speeds',
                                 lambda m, i=i: got['wheels'].__setitem__(i, m.step), RELIABLE)
        node.create_subscription(LedColour, f'/sbot_{i}/led',
                                 lambda m, i=i: got['led'].__setitem__(i, m.step), RELIABLE)
    started = False

    def start(request, response):
        nonlocal started
        started = True
        response.success = True
        return response

    from std_srvs.srv import Trigger
    node.create_service(Trigger, '/sim/start', start)
    node.get_logger().info('ready')
    while rclpy.ok() and not started:
        executor.spin_once(timeout_sec=0.05)
    while rclpy.ok() and any(p.get_subscription_count() == 0 for p in scans):
        executor.spin_once(timeout_sec=0.05)
    node.get_logger().info('stepping')
    names = [f'sbot_{i}' for i in range(robots)]
    for step in range(steps + 1):
        msg = SwarmState(step=step)
        msg.header.stamp = _stamp(step)
        msg.robots = [RobotState(name=n) for n in names]
        state.publish(msg)
        if step == steps:
            break
        pending = range(robots)
        sent = 0.0
        while rclpy.ok() and pending:
            if time.monotonic() - sent > 0.5:   # as sbot_sim: re-send to robots still silent
                for i in pending:
                    proxs[i].publish(Proximity(step=step))
                    scans[i].publish(CameraScan(step=step))
                sent = time.monotonic()
            executor.spin_once(timeout_sec=0.1)
            pending = [i for i in range(robots)
                       if got['wheels'][i] != step or got['led'][i] != step]
        clock.publish(Clock(clock=_stamp(step + 1)))
    while rclpy.ok():
        executor.spin_once(timeout_sec=0.1)


def run_controller(namespace: str) -> None:
    node = rclpy.create_node('controller', namespace=namespace)
    wheels = node.create_publisher(WheelSpeeds, 'wheel_speeds', RELIABLE)
    led = node.create_publisher(LedColour, 'led', RELIABLE)
    status = node.create_publisher(ControllerStatus, 'status', RELIABLE)

    def on_scan(msg: CameraScan) -> None:
        led.publish(LedColour(step=msg.step, colour=LedColour.WHITE))
        status.publish(ControllerStatus(step=msg.step))
        wheels.publish(WheelSpeeds(step=msg.step))

    node.create_subscription(CameraScan, 'camera_scan', on_scan, qos_profile_sensor_data)
    node.create_subscription(Proximity, 'proximity', lambda m: None, qos_profile_sensor_data)
    node.get_logger().info('ready')
    rclpy.spin(node)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('role', choices=('sim', 'controller'))
    parser.add_argument('--robots', type=int, default=10)
    parser.add_argument('--steps', type=int, default=1000)
    parser.add_argument('--ns', default='/sbot_0')
    args = parser.parse_args(rclpy.utilities.remove_ros_args(sys.argv)[1:])
    rclpy.init()
    try:
        if args.role == 'sim':
            run_sim(args.robots, args.steps)
        else:
            run_controller(args.ns)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
