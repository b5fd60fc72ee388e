"""Every benchmark of docs/performance.md in one command (`make bench`), each printing its
own figures.

    python bench/run_all.py            # all
    python bench/run_all.py headless   # one or more of: headless sim ros bag sweep pacing
                                       # perception
"""

from pathlib import Path
import subprocess
import sys

BENCH = Path(__file__).resolve().parent
SUITE = {
    'headless': ['bench_headless.py'],
    'sim': ['bench_sim_step.py'],
    'bag': ['bench_bag_scoring.py'],
    'ros': ['bench_ros_graph.py'],
    'sweep': ['bench_sweep.py'],
    'pacing': ['bench_pacing.py'],
    'perception': ['bench_perception.py'],
}


def main() -> int:
    chosen = sys.argv[1:] or list(SUITE)
    failed = []
    for name in chosen:
        for script in SUITE[name]:
            path = BENCH / script
            if not path.exists():
                print(f'== {script}: missing', flush=True)
                failed.append(script)
                continue
            print(f'== {script}', flush=True)
            if subprocess.run([sys.executable, str(path)]).returncode != 0:
                failed.append(script)
    print('== all targets met' if not failed else f'== not met or failed: {", ".join(failed)}')
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
