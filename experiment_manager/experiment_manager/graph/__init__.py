"""The launch layer of a trial through the ROS graph.

- processes: the process set, one table (executable, arguments, ROS parameters, environment,
  death signal of every process), which the manager starts and launch files can follow;
- files: the trial's files (bag, logs, the specification stored with the bag);
- domain: the ROS domain lease and the environment every process of the trial runs in;
- launcher: starting and stopping the table's processes, each dying with the manager;
- monitor: the manager's own node, following the trial;
- startup: the start-up checks and the hung-controller restart policy;
- signals: Ctrl-C and SIGTERM, of which only the first interrupts;
- run: the run itself (prepare, start, wait until connected, follow, shut down);
- launch_table: the same table for the launch files (experiment_manager/launch/), their
  arguments and each process as a launch_ros Node.

Nothing here imports rclpy at import time: the table can be read and tested without ROS.
"""

from experiment_manager.graph.errors import TrialFailed
from experiment_manager.graph.processes import ProcessSpec, TrialGraph
from experiment_manager.graph.run import RosTrialResult, run_ros_trial

__all__ = ['ProcessSpec', 'RosTrialResult', 'run_ros_trial', 'TrialFailed', 'TrialGraph']
