# Chain formation (docs/design.md#experiments; source section 4.1), full size:
# 2 robot counts x 3 strategies x 10 x 10 probabilities x 100 seeds = 60,000 trials of 1000 s.
# Run:  experiment sweep experiment_manager/config/sweeps/chain_formation.yaml
#       (--scheduler tcp://HOST:8786 for a cluster; rerun the same command to resume)
# Plot: experiment plot results/chain_formation.csv
name: chain_formation
description: chains and max_distance at t = 1000 s, without prey
fixed:
  duration: 1000.0          # [s] t_exp
  prey_distance: 0.0        # [m] no prey
grid:
  strategy: [static, aligning, moving]
  robots: [5, 10]
  p_expl_to_chain: [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]  # [1/step]
  p_chain_to_expl: [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]  # [1/step]
  seed: {start: 0, count: 100}
