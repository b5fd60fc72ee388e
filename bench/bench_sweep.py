"""Sweep throughput on Dask (docs/performance.md#sweeps, target 4): 2 workers at least 1.8x
the trials per hour of 1.

    python bench/bench_sweep.py
    python bench/bench_sweep.py --trials 16 --duration 200 --repeat 3

The same small sweep (10 robots, moving, prey at 1.80 m, P = 0.01/0.01, consecutive seeds) is
run on a local cluster of 1 worker process and then of 2, each task being the sweep's own
`run_trial`. The clock runs from submitting the first trial to the last result; cluster start-up
is excluded, as it is paid once per sweep, not per trial. The two sizes alternate (--repeat
times each) and the fastest run of each is compared. Both must give the same rows. Beside it,
what the machine gives: two busy loops against one, and half of the same trials in two plain
processes against one (no Dask), which bounds what 2 workers can reach.
"""

import argparse
import logging
from pathlib import Path
import sys
import time

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'src'))

import dask  # noqa: E402
from distributed import as_completed, Client, LocalCluster  # noqa: E402
from sbot_core.experiments.sweep import run_trial  # noqa: E402
from sbot_core.experiments.trial_spec import TrialSpec  # noqa: E402

TARGET = 1.8


def _busy(n: int = 20_000_000) -> int:
    x = 0
    for i in range(n):
        x += i
    return x


def machine_parallelism() -> float:
    """Throughput of 2 busy processes over 1: what this machine's 2 cores give right now.

    A shared VM whose host takes CPU from it (steal time) gives less than 2; the sweep cannot
    scale beyond this, so it is printed beside the sweep's own speed-up."""
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_busy, [1000, 1000]))           # start both workers first
        started = time.perf_counter()
        pool.submit(_busy).result()
        one = time.perf_counter() - started
        started = time.perf_counter()
        list(pool.map(_busy, [20_000_000] * 2))
        two = time.perf_counter() - started
    return 2 * one / two


def _run_chunk(specs: list) -> int:
    for spec in specs:
        run_trial(spec)
    return len(specs)


def plain_parallelism(specs: list) -> float:
    """Throughput of the same trials in 2 plain processes over 1 (no Dask): what the machine's
    2 cores give for this very work right now, the bound of any 2-worker sweep.

    Two trials at once run slower each than one alone on this VM (shared caches, memory and
    host), by more than two busy loops do; this ceiling is measured on the trials themselves."""
    from concurrent.futures import ProcessPoolExecutor
    half = specs[:max(1, len(specs) // 2)]
    with ProcessPoolExecutor(2) as pool:
        list(pool.map(_run_chunk, [half[:1], half[:1]]))   # start and warm both processes
        started = time.perf_counter()
        pool.submit(_run_chunk, half).result()
        one = time.perf_counter() - started
        started = time.perf_counter()
        list(pool.map(_run_chunk, [half, half]))
        two = time.perf_counter() - started
    return 2 * one / two


def run(specs: list, workers: int) -> tuple[float, dict]:
    # As `experiment sweep` runs its local cluster: no dashboard, no worker profiler.
    with dask.config.set({'distributed.worker.profile.enabled': False}), \
            LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                         dashboard_address=None, silence_logs=logging.ERROR) as cluster, \
            Client(cluster) as client:
        client.wait_for_workers(workers)
        # Warm each worker up (imports, pybullet) outside the timed part.
        client.run(lambda: __import__('sbot_core.experiments.headless'))
        started = time.perf_counter()
        futures = [client.submit(run_trial, s, pure=False) for s in specs]
        rows = {}
        for future in as_completed(futures):
            row = future.result()
            rows[row['trial_id']] = row
        return time.perf_counter() - started, rows


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument('--trials', type=int, default=24)
    parser.add_argument('--duration', type=float, default=150.0, help='simulated s per trial')
    parser.add_argument('--repeat', type=int, default=3,
                        help='runs of each cluster size, alternating 1, 2, 1, 2, ...; the '
                        'fastest of each is compared (the machine is shared and noisy)')
    args = parser.parse_args()
    specs = [TrialSpec(strategy='moving', robots=10, prey_distance=1.8, seed=seed,
                       duration=args.duration).to_dict() for seed in range(args.trials)]
    capacity = machine_parallelism()
    print(f'machine: 2 busy processes give {capacity:.2f}x the throughput of 1', flush=True)
    plain = plain_parallelism(specs)
    print(f'machine: 2 plain processes running these trials give {plain:.2f}x the throughput '
          'of 1', flush=True)
    figures = {}
    for _ in range(max(1, args.repeat)):
        for workers in (1, 2):
            wall, rows = run(specs, workers)
            errors = [r for r in rows.values() if r['status'] != 'ok']
            if workers not in figures or wall < figures[workers][0]:
                figures[workers] = (wall, rows)
            print(f'{workers} worker{"s" if workers > 1 else " "}: {len(rows)} trials in '
                  f'{wall:6.1f} s = {3600 * len(rows) / wall:7.0f} trials/hour'
                  f'{f", {len(errors)} errors" if errors else ""}', flush=True)
    print(f'fastest: 1 worker {3600 * len(specs) / figures[1][0]:.0f} trials/hour, '
          f'2 workers {3600 * len(specs) / figures[2][0]:.0f} trials/hour')
    speedup = figures[1][0] / figures[2][0]
    keys = ('success', 'completion_time', 'chains', 'max_distance')
    same = all(all(figures[1][1][t][k] == figures[2][1][t][k] for k in keys)
               for t in figures[1][1])
    print(f'speed-up 2 workers / 1 worker: {speedup:.2f}x (the machine\'s own: busy loops '
          f'{capacity:.2f}x, these trials without Dask {plain:.2f}x); same results: {same}')
    passed = speedup >= TARGET and same
    print(f'   {"PASS" if passed else "FAIL"}  2 workers >= {TARGET}x the trials per hour of 1')
    return 0 if passed else 1


if __name__ == '__main__':
    sys.exit(main())
