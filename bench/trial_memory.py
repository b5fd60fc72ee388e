"""The memory of one process that runs short ROS-graph trials one after another, without Dask:
what the trial code itself keeps from trial to trial (docs/reliability.md, soak).

    python bench/trial_memory.py 14
"""

import gc
from pathlib import Path
import sys
import tempfile

import psutil

from experiment_manager.graph import run_ros_trial
from sbot_core.experiments.trial_spec import TrialSpec


def main() -> int:
    trials = int(sys.argv[1]) if len(sys.argv) > 1 else 14
    me = psutil.Process()
    with tempfile.TemporaryDirectory(prefix='sbot_trial_memory_') as work:
        print('trial  RSS [MiB]  Python objects  threads')
        for seed in range(trials):
            spec = TrialSpec(robots=3, duration=5.0, strategy='moving', prey_distance=1.8,
                             seed=seed)
            run_ros_trial(spec, Path(work) / f'bag{seed}')
            gc.collect()
            print(f'{seed:5d}  {me.memory_info().rss / 2 ** 20:9.1f}  {len(gc.get_objects()):14d}'
                  f'  {me.num_threads():7d}', flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
