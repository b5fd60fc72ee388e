"""ROS-free core of the s-bot chain-formation stack.

The ROS packages (sbot_sim, sbot_controller, experiment_manager) are thin shells around this
library; the headless runner and the Dask sweeps call the same code.
"""

__version__ = '0.1.0'
