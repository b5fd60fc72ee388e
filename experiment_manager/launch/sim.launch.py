"""The sim alone, as a trial starts it, with no recorder and no manager.

    ros2 launch experiment_manager sim.launch.py robots:=5 prey_distance:=1.8

It steps once every robot's controller is connected (or after its startup_timeout), and
idles after `duration`. Watch it in RViz2 (rviz/swarm.rviz) or Foxglove.
"""

from experiment_manager.graph.launch_table import (
    SIM_ARGUMENTS, launch_description, sim_processes)


def generate_launch_description():
    return launch_description(SIM_ARGUMENTS, sim_processes)
