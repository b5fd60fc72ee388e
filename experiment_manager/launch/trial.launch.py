"""A whole trial: the sim, one controller per robot in /sbot_<i>, the recorder.

    ros2 launch experiment_manager trial.launch.py robots:=10 strategy:=moving \
        prey_distance:=1.8 seed:=7 bag:=bags/t7

The arguments are those of `experiment trial` under the field names of a trial file
(`ros2 launch experiment_manager trial.launch.py --show-args`), and the processes are its
process table (experiment_manager/graph/processes.py). The sim starts once the recorder and
every controller are connected, and idles after `duration`; Ctrl-C closes the bag. Score it
with `experiment score BAG`.
"""

from experiment_manager.graph.launch_table import (
    TRIAL_ARGUMENTS, launch_description, trial_processes)


def generate_launch_description():
    return launch_description(TRIAL_ARGUMENTS, trial_processes)
