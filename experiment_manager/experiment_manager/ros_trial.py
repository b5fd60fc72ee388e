"""One trial through the ROS graph; the launch layer itself is experiment_manager.graph.

Kept so that `from experiment_manager.ros_trial import run_ros_trial` goes on working.
"""

from experiment_manager.graph import RosTrialResult, run_ros_trial, TrialFailed, TrialGraph
from experiment_manager.graph.processes import controller_parameters, executable

__all__ = ['controller_parameters', 'executable', 'RosTrialResult', 'run_ros_trial',
           'TrialFailed', 'TrialGraph']
