"""A whole trial: the sim, one controller per robot in /sbot_<i>, the recorder.

    ros2 launch experiment_manager trial.launch.py robots:=10 strategy:=moving \
        prey_distance:=1.8 seed:=7 bag:=bags/t7

The arguments are those of `experiment trial` under the field names of a trial file
(`ros2 launch experiment_manager trial.launch.py --show-args`), and the processes are its
process table (experiment_manager/graph/processes.py). The sim starts once the recorder and
every controller are connected, and idles after `duration`; Ctrl-C closes the bag. Score it
with `experiment score BAG`.
"""

from experiment_manager.graph import launch_table
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _nodes(context) -> list:
    values = {a.name: LaunchConfiguration(a.name).perform(context)
              for a in launch_table.TRIAL_ARGUMENTS}
    return [Node(**launch_table.node_arguments(p))
            for p in launch_table.trial_processes(values)]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        *(DeclareLaunchArgument(a.name, default_value=a.default, description=a.description)
          for a in launch_table.TRIAL_ARGUMENTS),
        OpaqueFunction(function=_nodes)])
