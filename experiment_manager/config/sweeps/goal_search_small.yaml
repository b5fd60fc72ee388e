# Goal search, small: 10 robots on a 3 x 3 subset of the grid, 2 seeds, trials of at most 200 s;
# prey at 1.80, 2.25, 2.70 m for every strategy and at 3.15 m for moving:
# (3 x 3 + 1) x 3 x 3 x 2 = 180 trials, a few minutes on 2 cores.
#   experiment sweep experiment_manager/config/sweeps/goal_search_small.yaml
#   experiment plot results/goal_search_small.csv
name: goal_search_small
description: success rate and completion time within 200 s (small subset)
fixed:
  duration: 200.0           # [s] t_exp of this small version
  robots: 10
  stop_on_success: true
grid:
  p_expl_to_chain: [0.001, 0.01, 0.1]       # [1/step]
  p_chain_to_expl: [0.001, 0.01, 0.1]       # [1/step]
  seed: {start: 0, count: 2}
grids:
  - strategy: [static, aligning, moving]
    prey_distance: [1.80, 2.25, 2.70]       # [m]
  - strategy: [moving]
    prey_distance: [3.15]                   # [m]
