"""The sim alone, as a trial starts it, with no recorder and no manager.

    ros2 launch experiment_manager sim.launch.py robots:=5 prey_distance:=1.8

It steps once every robot's controller is connected (or after its startup_timeout), and
idles after `duration`. Watch it in RViz2 (rviz/swarm.rviz) or Foxglove.
"""

from experiment_manager.graph import launch_table
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def _nodes(context) -> list:
    values = {a.name: LaunchConfiguration(a.name).perform(context)
              for a in launch_table.SIM_ARGUMENTS}
    return [Node(**launch_table.node_arguments(p))
            for p in launch_table.sim_processes(values)]


def generate_launch_description() -> LaunchDescription:
    return LaunchDescription([
        *(DeclareLaunchArgument(a.name, default_value=a.default, description=a.description)
          for a in launch_table.SIM_ARGUMENTS),
        OpaqueFunction(function=_nodes)])
