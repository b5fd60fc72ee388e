# The reproduction of the source's goal-search experiment (section 5.1) behind docs/results.md:
# 10 robots, 5 x 5 probabilities, 20 seeds; the prey at 1.80, 2.25, 2.70 m for every strategy
# and at 3.15, 3.60, 4.05 m for moving: (3 x 3 + 3) x 25 x 20 = 6,000 trials of at most 1000 s
# (about 3 h on 2 cores).
# Run:    make reproduce          (both experiments; rerun to resume)
# Redraw: make results            (docs/results.md and its figures from the committed CSVs)
name: reproduction_goal_search
description: success rate and completion time, prey at 1.80 to 4.05 m (5 x 5 grid, 20 seeds)
fixed:
  duration: 1000.0          # [s] t_exp: the completion time of a trial that never finds it
  robots: 10
  stop_on_success: true     # the measures are fixed at the step the prey is found
grid:
  p_expl_to_chain: [0.001, 0.005, 0.01, 0.1, 1.0]   # [1/step]
  p_chain_to_expl: [0.001, 0.005, 0.01, 0.1, 1.0]   # [1/step]
  seed: {start: 0, count: 20}
grids:
  - strategy: [static, aligning, moving]
    prey_distance: [1.80, 2.25, 2.70]               # [m] nest centre to prey centre
  - strategy: [moving]
    prey_distance: [3.15, 3.60, 4.05]               # [m] only the moving strategy reaches these
