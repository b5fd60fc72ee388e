# Soak: 50 short ROS-graph trials back to back (3 robots, 5 s each, seeds 0..49), run by
# bench/soak.py (make soak), which checks that they leave nothing behind (docs/reliability.md).
#   python bench/soak.py                 # all 50
#   python bench/soak.py --trials 10     # the first 10
name: soak
description: short ROS-graph trials back to back, for leaks
fixed:
  duration: 5.0             # [s]
  robots: 3
  strategy: moving
  prey_distance: 1.8        # [m]
grid:
  seed: {start: 0, count: 50}
