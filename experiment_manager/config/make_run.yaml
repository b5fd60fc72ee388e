# The main job of `make run`: one goal-search trial through the ROS graph
# (docs/design.md#experiments).
strategy: moving
robots: 10
prey_distance: 1.80       # [m] the simplest goal-search set-up: n = 3 chain members
p_expl_to_chain: 0.01
p_chain_to_expl: 0.01
seed: 1
duration: 1000.0          # [s] t_exp; the trial stops early at success
stop_on_success: true
