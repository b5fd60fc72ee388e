# Goal search (docs/design.md#experiments; source section 5.1), full size: 10 robots,
# 10 x 10 probabilities,
# prey at 1.80, 2.25, 2.70 m for every strategy and also at 3.15, 3.60, 4.05 m for moving,
# 100 seeds: (3 x 3 + 3) x 100 x 100 = 120,000 trials of at most 1000 s.
# Run:  experiment sweep experiment_manager/config/sweeps/goal_search.yaml
# Plot: experiment plot results/goal_search.csv
name: goal_search
description: success rate and completion time, prey at 1.80 to 4.05 m
fixed:
  duration: 1000.0          # [s] t_exp: the completion time of a trial that never finds the prey
  robots: 10
  stop_on_success: true     # the measures are fixed at the step the prey is found
grid:
  p_expl_to_chain: [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]  # [1/step]
  p_chain_to_expl: [0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]  # [1/step]
  seed: {start: 0, count: 100}
grids:                      # the sweep is the union of these sub-grids (each adds to `grid`)
  - strategy: [static, aligning, moving]
    prey_distance: [1.80, 2.25, 2.70]       # [m] nest centre to prey centre
  - strategy: [moving]
    prey_distance: [3.15, 3.60, 4.05]       # [m] only the moving strategy reaches these
