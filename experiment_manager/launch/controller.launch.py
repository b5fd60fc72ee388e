"""One robot's controller beside its driver (a real s-bot's, or the sim's).

    ros2 launch experiment_manager controller.launch.py robot:=3 namespace:=/sbot_3 seed:=7

The controller of robot `robot` exactly as a trial starts it (experiment_manager/graph/
processes.py): the trial's controller parameters, its own seed, in the driver's namespace.
Check the driver first with `experiment check-driver --namespace /sbot_3`.
"""

from experiment_manager.graph import launch_table
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _nodes(context) -> list:
    values = {a.name: LaunchConfiguration(a.name).perform(context)
              for a in launch_table.CONTROLLER_ARGUMENTS}
    return [Node(**launch_table.node_arguments(p))
            for p in launch_table.controller_processes(values)]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        *(DeclareLaunchArgument(a.name, default_value=a.default, description=a.description)
          for a in launch_table.CONTROLLER_ARGUMENTS),
        OpaqueFunction(function=_nodes)])
