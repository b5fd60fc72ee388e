"""All controllers of a trial as nodes of one process (an option of experiment trial).

    ros2 run sbot_controller controllers --robots 10 --seeds 1,2,... --params-file p.yaml

Each node is the same ControllerNode as `controller`, in its robot's namespace /sbot_<i>; one
executor serves them all. Saves N-1 Python interpreters at the price of one core.
"""

import argparse
import sys

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.utilities import remove_ros_args
from sbot_controller.controller_node import ControllerNode


def main(args=None) -> None:
    argv = remove_ros_args(args)
    parser = argparse.ArgumentParser(prog='controllers', description=__doc__.splitlines()[0])
    parser.add_argument('--robots', type=int, required=True, help='number of robots')
    parser.add_argument('--seeds', required=True,
                        help='comma-separated controller seeds, one per robot')
    parser.add_argument('--params-file', help='ROS parameter file applied to every node')
    opts = parser.parse_args(argv[1:])
    seeds = [int(s) for s in opts.seeds.split(',')]
    if len(seeds) != opts.robots:
        parser.error(f'--seeds has {len(seeds)} values for {opts.robots} robots')
    ros_args = ['--ros-args', '--params-file', opts.params_file] if opts.params_file else []
    # The command line's own --ros-args (e.g. -p strategy:=static, use_sim_time) apply to
    # every node too; --params-file comes after them.
    rclpy.init(args=list(sys.argv if args is None else args) + ros_args)
    nodes = []
    executor = SingleThreadedExecutor()
    try:
        for i, seed in enumerate(seeds):
            node = ControllerNode(namespace=f'/sbot_{i}',
                                  parameter_overrides=[Parameter('seed', value=seed)])
            nodes.append(node)
            executor.add_node(node)
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
