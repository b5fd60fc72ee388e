# The reproduction of the source's chain-formation experiment (section 4.1) behind
# docs/results.md: 2 robot counts x 3 strategies x 5 x 5 probabilities x 20 seeds = 3,000
# trials of 1000 s (about 1.5 h on 2 cores).
# Run:    make reproduce          (both experiments; rerun to resume)
# Redraw: make results            (docs/results.md and its figures from the committed CSVs)
name: reproduction_chain_formation
description: chains and max_distance at t = 1000 s, without prey (5 x 5 grid, 20 seeds)
fixed:
  duration: 1000.0          # [s] t_exp
  prey_distance: 0.0        # [m] no prey
grid:
  strategy: [static, aligning, moving]
  robots: [5, 10]
  p_expl_to_chain: [0.001, 0.005, 0.01, 0.1, 1.0]   # [1/step]
  p_chain_to_expl: [0.001, 0.005, 0.01, 0.1, 1.0]   # [1/step]
  seed: {start: 0, count: 20}
