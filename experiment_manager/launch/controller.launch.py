"""One robot's controller beside its driver (a real s-bot's, or the sim's).

    ros2 launch experiment_manager controller.launch.py robot:=3 namespace:=/sbot_3 seed:=7

The controller of robot `robot` exactly as a trial starts it (experiment_manager/graph/
processes.py): the trial's controller parameters, its own seed, in the driver's namespace.
Check the driver first with `experiment check-driver --namespace /sbot_3`.
"""

from experiment_manager.graph.launch_table import (
    CONTROLLER_ARGUMENTS, launch_description, controller_processes)


def generate_launch_description():
    return launch_description(CONTROLLER_ARGUMENTS, controller_processes)
