"""`experiment sweep CONFIG`: run a sweep's trials on Dask distributed, resumably.

    experiment sweep experiment_manager/config/sweeps/chain_formation_small.yaml
    experiment sweep SWEEP.yaml --workers 8 --memory-limit 2GiB
    experiment sweep SWEEP.yaml --scheduler tcp://head-node:8786     # an existing cluster

By default a LocalCluster with one worker process per core (processes, one thread each: the
trials are CPU-bound Python) runs the trials; `--scheduler` connects to a running scheduler
instead (e.g. one that dask-jobqueue started on SLURM; its workers need this workspace
installed; headless trials need only the core, `pip install src`). Each trial is one task,
`sbot_core.experiments.sweep.run_trial(spec)` (ROS-graph trials, with --ros:
`experiment_manager.sweep_ros.run_ros_trial_row`); a bounded number of them is in flight at a
time and each finished one is appended to the results file at once, so a stopped sweep loses
only the trials that were running. Rerunning the same command skips the trials already in the
results file.
"""

import argparse
import logging
import os
from pathlib import Path
import sys
import time

from experiment_manager.sweep_ros import run_ros_trial_row
from sbot_core.experiments.sweep import (
    backup_path, bag_root, default_results_path, error_row, load_sweep, read_results,
    ResultsFile, run_trial, STATUS_OK, SweepError)


def _log(message: str) -> None:
    print(f'sweep: {message}', file=sys.stderr, flush=True)


def _duration(seconds: float) -> str:
    seconds = int(round(seconds))
    h, rest = divmod(seconds, 3600)
    m, s = divmod(rest, 60)
    return f'{h}:{m:02d}:{s:02d}' if h else f'{m}:{s:02d}'


def _client(args, todo: int):
    """A dask Client: connected to --scheduler, or owning a new LocalCluster."""
    import dask
    from distributed import Client, LocalCluster
    if args.scheduler:
        client = Client(args.scheduler, timeout='30s')
        return client, None, f'scheduler {args.scheduler}'
    workers = args.workers or os.cpu_count() or 1
    workers = max(1, min(workers, todo))
    if args.threads < 1:
        raise SweepError('--threads must be >= 1')
    # Nothing reads the workers' statistical profiles here (no dashboard, no client.profile()),
    # so the profiler is off. On, it samples the running task every 10 ms and keeps a profile
    # per second for the last 1000 s (distributed.admin.low-level-log-length): a worker grew
    # by about 0.4 MiB per ROS-graph trial for its first thousand seconds (docs/reliability.md).
    with dask.config.set({'distributed.worker.profile.enabled': False}):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=args.threads,
                               processes=True, memory_limit=args.memory_limit,
                               dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster, (f'local cluster of {workers} worker process'
                                      f'{"es" if workers > 1 else ""} x {args.threads} '
                                      f'thread{"s" if args.threads > 1 else ""}')


def _slots(client) -> int:
    """Tasks to keep in flight: two per worker thread, so no worker idles between tasks."""
    try:
        threads = sum(client.nthreads().values())
    except Exception:
        threads = 0
    return max(4, 2 * threads)


def main(args: argparse.Namespace) -> int:
    try:
        config = load_sweep(args.config)
        trials = config.trials()
    except SweepError as exc:
        print(f'experiment sweep: {exc}', file=sys.stderr)
        return 2
    if args.limit is not None:
        if args.limit < 0:
            print('experiment sweep: --limit must be >= 0', file=sys.stderr)
            return 2
        trials = trials[:args.limit]
    results_path = Path(args.results) if args.results \
        else default_results_path(config, args.ros)
    mode = 'ros' if args.ros else 'headless'
    bags = str(bag_root(results_path)) if args.ros else None
    if args.dry_run:      # count only: create nothing, lock nothing
        try:
            rows = read_results(results_path) if results_path.exists() else []
        except SweepError as exc:
            print(f'experiment sweep: {exc}', file=sys.stderr)
            return 2
        done = {r['trial_id'] for r in rows
                if r['status'] == STATUS_OK or not args.retry_errors}
        todo = [t for t in trials if t.trial_id not in done]
        _log(f'{config.name}: {len(trials)} trials, {len(trials) - len(todo)} already in '
             f'{results_path}, {len(todo)} to run ({mode}); dry run, nothing started')
        return 0
    try:
        results = ResultsFile(results_path).open()
    except SweepError as exc:
        print(f'experiment sweep: {exc}', file=sys.stderr)
        return 2
    try:
        if results.repaired:
            _log(f'{results_path}: dropped a last row cut by an interrupted write')
        if results.upgraded:
            _log(f'{results_path}: written by an older version; rewritten with the columns '
                 f'this one writes (the new ones empty), the old file kept as '
                 f'{backup_path(results_path)}')
        done = results.finished_ids(include_errors=not args.retry_errors)
        todo = [t for t in trials if t.trial_id not in done]
        _log(f'{config.name}: {len(trials)} trials, {len(trials) - len(todo)} already in '
             f'{results_path}, {len(todo)} to run ({mode})')
        if not todo:
            _log(f'nothing to run; plot with: experiment plot {results_path}')
            return 0
        return _run(args, config, trials, todo, results, mode, bags)
    finally:
        results.close()


def _run(args, config, trials, todo, results, mode, bags) -> int:
    from distributed import as_completed
    from tqdm import tqdm

    started = time.monotonic()
    client, cluster, where = _client(args, len(todo))
    _log(f'running on {where}')
    bar = tqdm(total=len(trials), initial=len(trials) - len(todo), unit='trial',
               desc=config.name, file=sys.stderr, dynamic_ncols=True, smoothing=0.05,
               disable=args.no_progress, mininterval=0.5)
    counts = {'ok': 0, 'error': 0}
    pending = {}
    queue = iter(todo)
    futures = as_completed()

    def submit_next() -> bool:
        trial = next(queue, None)
        if trial is None:
            return False
        if mode == 'ros':
            future = client.submit(run_ros_trial_row, trial.spec_dict(), bags,
                                   key=f'trial-{trial.trial_id}', pure=False, retries=0)
        else:
            future = client.submit(run_trial, trial.spec_dict(), key=f'trial-{trial.trial_id}',
                                   pure=False, retries=0)
        pending[future.key] = (future, trial)
        futures.add(future)
        return True

    interrupted = False
    try:
        slots, checked = _slots(client), time.monotonic()
        for _ in range(slots):
            if not submit_next():
                break
        for future in futures:
            _, trial = pending.pop(future.key)
            try:
                row = future.result()
            except Exception as exc:   # the worker died, the task was lost...
                row = error_row(trial.spec_dict(), mode, exc)
            row['trial_id'] = trial.trial_id
            results.append(row)
            counts['ok' if row['status'] == STATUS_OK else 'error'] += 1
            if row['status'] != STATUS_OK:
                bar.write(f'sweep: trial {trial.trial_id} failed: {row["error"]}',
                          file=sys.stderr)
            bar.set_postfix(ok=counts['ok'], errors=counts['error'], refresh=False)
            bar.update(1)
            future.release()
            if time.monotonic() - checked > 10.0:   # workers may come and go on a cluster
                slots, checked = _slots(client), time.monotonic()
            while len(pending) < slots and submit_next():
                pass
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
        if pending:
            try:
                client.cancel([f for f, _ in pending.values()], force=True)
            except Exception:
                pass
        try:
            client.close(timeout=10)
        except Exception:
            pass
        if cluster is not None:
            try:
                cluster.close(timeout=20)
            except Exception:
                pass
    elapsed = time.monotonic() - started
    ran = counts['ok'] + counts['error']
    _log(f'{ran} trials in {_duration(elapsed)} ({counts["ok"]} ok, {counts["error"]} '
         f'failed); results: {results.path}')
    if interrupted:
        _log(f'interrupted: {len(todo) - ran} trials not run; the same command resumes')
        return 130
    if counts['error']:
        _log(f'{counts["error"]} trials failed (status=error, the error text in the results); '
             'rerun with --retry-errors to run them again')
    _log(f'plot with: experiment plot {results.path}')
    return 1 if counts['error'] else 0
