# Chain formation, small: the full experiment's shape on a 3 x 3 corner-to-corner subset of the
# grid, 2 seeds and 200 s trials: 2 x 3 x 3 x 3 x 2 = 108 trials, a few minutes on 2 cores.
#   experiment sweep experiment_manager/config/sweeps/chain_formation_small.yaml
#   experiment plot results/chain_formation_small.csv
name: chain_formation_small
description: chains and max_distance at t = 200 s, without prey (small subset)
fixed:
  duration: 200.0           # [s]
  prey_distance: 0.0        # [m] no prey
grid:
  strategy: [static, aligning, moving]
  robots: [5, 10]
  p_expl_to_chain: [0.001, 0.01, 0.1]       # [1/step]
  p_chain_to_expl: [0.001, 0.01, 0.1]       # [1/step]
  seed: {start: 0, count: 2}
