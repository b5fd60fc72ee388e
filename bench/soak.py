"""Soak: short ROS-graph trials back to back in one sweep, and what they leave behind.

    python bench/soak.py                  # the 50 trials of config/sweeps/soak.yaml
    python bench/soak.py --trials 10      # the first 10 (a loaded machine)

One `experiment sweep --ros` on one worker runs the trials. Every process it starts carries a
marker in its environment, so what is left of it afterwards is found whoever its parent has
become, while other work on the machine (another sweep, tests) is told apart. Sampled before
and after: processes and their threads and fds, /dev/shm entries not mapped by any living
process, leased ROS domains; during the sweep, the memory (RSS), threads and fds of the
long-lived processes (the sweep's own, Dask's worker) once the first trials are done
(warm) and at the last trial. Prints the figures; exits 1 on a leak or a failed trial
(docs/reliability.md).
"""

import argparse
import csv
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
import uuid

import psutil

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / 'experiment_manager'))
from experiment_manager.ros_domain import DOMAIN_RANGE, LOCK_DIR  # noqa: E402
from experiment_manager.shm_cleanup import (  # noqa: E402
    _FILE, _LOCK, MIN_AGE_S, remove_zombie_segments)

CONFIG = REPO / 'experiment_manager' / 'config' / 'sweeps' / 'soak.yaml'
MARK = 'SBOT_SOAK_MARK'
SHM = Path('/dev/shm')
#: Trials done before the long-lived processes are measured the first time (imports, caches
#: and Dask's own start-up are behind them by then).
WARM_TRIALS = 3
#: RSS growth of a long-lived process from warm to the end that counts as a leak.
RSS_SLACK_MIB = 40.0
RSS_SLACK_REL = 0.15
#: Threads or fds a long-lived process may gain from warm to the end (Dask's pools vary).
THREAD_SLACK = 4
FD_SLACK = 8


def marked(mark: str) -> list[psutil.Process]:
    """Living processes whose environment carries `mark` (zombies are on their way out)."""
    found = []
    for proc in psutil.process_iter():
        try:
            if proc.pid == os.getpid() or proc.status() == psutil.STATUS_ZOMBIE:
                continue
            if proc.environ().get(MARK) == mark:
                found.append(proc)
        except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
            pass
    return found


def totals(procs: list[psutil.Process]) -> tuple[int, int, int]:
    """(processes, threads, fds) of `procs`, the vanished ones left out."""
    count = threads = fds = 0
    for proc in procs:
        try:
            threads += proc.num_threads()
            fds += proc.num_fds()
            count += 1
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            pass
    return count, threads, fds


def shm_entries() -> set[str]:
    try:
        return {p.name for p in SHM.iterdir()}
    except OSError:
        return set()


def shm_in_use(names: set[str]) -> set[str]:
    """Those of `names` some living process uses: mapped, or a Fast DDS segment's lock or
    mutex file whose segment is mapped (the names of shm_cleanup)."""
    mapped = shm_mapped()
    bases = {_base(n) for n in mapped} - {None}
    return {n for n in names if n in mapped or _base(n) in bases}


def _base(name: str) -> str | None:
    """The Fast DDS segment a /dev/shm name belongs to, if it is one of its files."""
    for pattern in (_LOCK, _FILE):
        match = pattern.match(name)
        if match:
            return match.group(1)
    return None


def shm_mapped(procs=None) -> set[str]:
    """/dev/shm names some living process (of `procs`, default any) has mapped."""
    names = set()
    for proc in psutil.process_iter() if procs is None else procs:
        try:
            with open(f'/proc/{proc.pid}/maps') as maps:
                for line in maps:
                    if '/dev/shm/' in line:
                        names.add(line.rsplit('/dev/shm/', 1)[1].split()[0])
        except OSError:
            pass
    return names


def leased_domains() -> set[int]:
    """Domain ids whose lock file someone holds."""
    import fcntl
    held = set()
    for domain_id in DOMAIN_RANGE:
        path = LOCK_DIR / f'{domain_id}.lock'
        if not path.exists():
            continue
        fd = os.open(path, os.O_RDWR)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            held.add(domain_id)
        finally:
            os.close(fd)
    return held


def held_by(procs: list[psutil.Process]) -> set[int]:
    """Domain ids whose lock file one of `procs` has open (and so holds the lease of)."""
    held = set()
    for proc in procs:
        try:
            for f in proc.open_files():
                path = Path(f.path)
                if path.parent == LOCK_DIR and path.suffix == '.lock':
                    held.add(int(path.stem))
        except (psutil.NoSuchProcess, psutil.AccessDenied, ValueError):
            pass
    return held


def label(proc: psutil.Process) -> str:
    """A long-lived process's role, from its command line."""
    try:
        line = ' '.join(proc.cmdline())
    except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
        return f'gone {proc.pid}'
    if 'resource_tracker' in line:
        return 'resource tracker'
    if 'spawn_main' in line or 'forkserver' in line:
        return 'dask worker' if 'spawn_main' in line else 'fork server'
    return f'python {proc.pid}'


def long_lived(root: psutil.Process) -> dict[str, psutil.Process]:
    """The sweep's own process and Dask's under it (its worker, multiprocessing's resource
    tracker or fork server), by role; not the trials' processes nor short-lived helpers."""
    found = {'sweep': root}
    try:
        for child in root.children(recursive=True):
            role = label(child)
            if not role.startswith(('python', 'gone')):
                found[role] = child
    except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
        pass
    return found


def trial_running(root: psutil.Process) -> bool:
    """Whether some trial's sim runs under the sweep (its nodes run from install/)."""
    try:
        return any('sbot_sim' in ' '.join(c.cmdline()) for c in root.children(recursive=True))
    except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
        return False


def measure(procs: dict[str, psutil.Process]) -> dict[str, tuple[float, int, int]]:
    """role -> (RSS [MiB], threads, fds)."""
    figures = {}
    for role, proc in procs.items():
        try:
            figures[role] = (proc.memory_info().rss / 2 ** 20, proc.num_threads(),
                             proc.num_fds())
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            pass
    return figures


def rows_done(results: Path) -> list[dict]:
    if not results.exists():
        return []
    with open(results, newline='') as f:
        return [r for r in csv.DictReader(f) if r.get('status') in ('ok', 'error')]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--trials', type=int, default=50, help='how many of the 50 (default all)')
    parser.add_argument('--keep', action='store_true', help='keep the results and bags folder')
    args = parser.parse_args()
    mark = uuid.uuid4().hex
    work = Path(tempfile.mkdtemp(prefix='sbot_soak_'))
    results = work / 'soak.csv'

    shm_before, domains_before = shm_entries(), leased_domains()
    env = dict(os.environ, **{MARK: mark, 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'})
    cmd = ['experiment', 'sweep', str(CONFIG), '--ros', '--workers', '1', '--results',
           str(results), '--limit', str(args.trials), '--no-progress']
    print(f'soak: {args.trials} ROS-graph trials ({CONFIG.name}) in {work}', flush=True)
    started = time.monotonic()
    log = open(work / 'sweep.log', 'w')
    sweep = subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT)
    root = psutil.Process(sweep.pid)
    warm = last = None            # (trials done, figures of the long-lived processes)
    series = {}                   # trials done -> the figures then
    soak_shm: set[str] = set()
    peak_trial_procs = 0
    while sweep.poll() is None:
        time.sleep(1.0)
        done = len(rows_done(results))
        procs = long_lived(root)
        # Measured mid-trial only: the worker hosts the trial's manager node (a DDS
        # participant, its threads and sockets) while a trial runs, and not between trials.
        if len(procs) > 1 and trial_running(root):
            figures = measure(procs)
            if warm is None and done >= min(WARM_TRIALS, args.trials - 1):
                warm = (done, figures)
            elif warm is not None and done > warm[0] and done < args.trials \
                    and set(warm[1]) <= set(figures):
                # during the last trial at the latest: after it the cluster shuts down
                last = (done, figures)
            if warm is not None and done < args.trials and set(warm[1]) <= set(figures):
                series[done] = figures
        ours = marked(mark)
        peak_trial_procs = max(peak_trial_procs, len(ours))
        # The /dev/shm entries of the soak's own processes (Fast DDS segments and ports,
        # multiprocessing's semaphores), to tell them from those of other jobs on the host.
        soak_shm |= shm_mapped(ours)
    sweep_ended = time.monotonic()
    elapsed = sweep_ended - started
    log.close()
    output = (work / 'sweep.log').read_text()
    time.sleep(2.0)       # the last exits, reaped by whoever their parent became
    left = marked(mark)
    left_procs, left_threads, left_fds = totals(left)
    shm_after = shm_entries()
    new_shm = shm_after - shm_before
    unused_new = new_shm - shm_in_use(new_shm)
    # What Fast DDS leaves on a clean exit too (its port files) the next trial's start removes
    # once older than MIN_AGE_S (shm_cleanup): do what it would, then count again.
    time.sleep(max(0.0, MIN_AGE_S + 1.0 - (time.monotonic() - sweep_ended)))
    remove_zombie_segments()
    after_cleanup = shm_entries() - shm_before
    unused_after_cleanup = after_cleanup - shm_in_use(after_cleanup)
    soak_bases = {_base(n) for n in soak_shm} - {None}
    leaked_shm = {n for n in unused_after_cleanup if n in soak_shm or _base(n) in soak_bases}
    domains_after = leased_domains()
    rows = rows_done(results)
    ok = sum(r['status'] == 'ok' for r in rows)

    print(f'soak: sweep exit {sweep.returncode}, {len(rows)} trials in {elapsed:.0f} s '
          f'({ok} ok), at most {peak_trial_procs} processes of it at once')
    print(f'processes left: {left_procs} (threads {left_threads}, fds {left_fds})')
    print(f'/dev/shm: {len(shm_before)} entries before, {len(shm_after)} after; {len(new_shm)} '
          f'new, {len(unused_new)} of them used by no living process; after the clean-up a '
          f'trial start runs: {len(unused_after_cleanup)}, of which the soak\'s own: '
          f'{len(leaked_shm)} (it used {len(soak_shm)} names; the others are other jobs\')')
    print(f'domains leased: {len(domains_before)} before, {len(domains_after)} after (by '
          f'processes of the soak: {len(held_by(left))})')
    leaks = []
    if warm and last:
        print(f'long-lived processes, after trial {warm[0]} -> after trial {last[0]}:')
        for role, (rss, threads, fds) in warm[1].items():
            if role not in last[1]:
                continue
            rss2, threads2, fds2 = last[1][role]
            print(f'  {role:<16} RSS {rss:7.1f} -> {rss2:7.1f} MiB   threads {threads} -> '
                  f'{threads2}   fds {fds} -> {fds2}')
            if rss2 - rss > max(RSS_SLACK_MIB, RSS_SLACK_REL * rss):
                leaks.append(f'{role} RSS grew {rss2 - rss:.1f} MiB')
            if threads2 - threads > THREAD_SLACK:
                leaks.append(f'{role} threads grew by {threads2 - threads}')
            if fds2 - fds > FD_SLACK:
                leaks.append(f'{role} fds grew by {fds2 - fds}')
        marks = sorted({k for k in series if k % 10 == 0} | {warm[0], max(series)})
        for role in warm[1]:
            points = [f'{series[k][role][0]:.1f}' for k in marks if role in series[k]]
            print(f'  {role:<16} RSS [MiB] after trials {marks}: {" ".join(points)}')
    else:
        print('long-lived processes: not measured (too few trials)')
    if left:
        leaks.append(f'{left_procs} processes left: '
                     + '; '.join(_line(p) for p in left[:5]))
    if leaked_shm:
        leaks.append(f'{len(leaked_shm)} /dev/shm entries of the soak nobody uses, left by '
                     f'the clean-up: {sorted(leaked_shm)[:5]}')
    if ok != args.trials or sweep.returncode != 0:
        leaks.append(f'{args.trials - ok} trials did not finish ok (sweep exit '
                     f'{sweep.returncode})\n{output[-2000:]}')
    if not args.keep:
        subprocess.run(['rm', '-rf', str(work)], check=False)
    for leak in leaks:
        print(f'soak: LEAK: {leak}')
    print('soak: nothing leaked' if not leaks else f'soak: {len(leaks)} problem(s)')
    return 1 if leaks else 0


def _line(proc: psutil.Process) -> str:
    try:
        return f'{proc.pid} {" ".join(proc.cmdline())[:120]}'
    except (psutil.NoSuchProcess, psutil.AccessDenied, psutil.ZombieProcess):
        return str(proc.pid)


if __name__ == '__main__':
    sys.exit(main())
