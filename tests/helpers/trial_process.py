"""`experiment trial` as a real process, and what it leaves behind once it is gone."""

import fcntl
import os
import subprocess
import time

import psutil

from experiment_manager.ros_domain import LOCK_DIR
from helpers.ros_process import executable


def experiment(*args, **kwargs) -> subprocess.Popen:
    """Start the installed `experiment` executable, its output captured as text."""
    return subprocess.Popen([str(executable('experiment_manager', 'experiment')), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            **kwargs)


def wait_for_stepping(bag_logs, proc: subprocess.Popen, settle_s: float = 3.0,
                      minimum_s: float = 60.0) -> None:
    """Wait until the trial's simulator logs that it steps, then `settle_s` more."""
    deadline = time.monotonic() + minimum_s
    while time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read()
        if (bag_logs / 'sim.log').exists() and 'stepping' in (bag_logs / 'sim.log').read_text():
            time.sleep(settle_s)
            return
        time.sleep(0.2)
    raise AssertionError('the trial never started stepping')


def command_line(proc: psutil.Process) -> str:
    """A process's command line, or '' once it is gone or a zombie (a short-lived helper of
    the manager's, such as the shared-memory clean-up, is one until it is reaped)."""
    try:
        return ' '.join(proc.cmdline())
    except (psutil.NoSuchProcess, psutil.ZombieProcess, psutil.AccessDenied):
        return ''


def with_argument(root_pid: int, argument: str) -> list:
    """The descendants of root_pid whose command line holds `argument`."""
    try:
        children = psutil.Process(root_pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []
    return [p for p in children if argument in command_line(p)]


def living(procs: list) -> list:
    """Those of `procs` still running. An exited process nobody reaps (its parent gone)
    counts as gone: its main thread is, its last threads are about to be."""
    alive = []
    for proc in procs:
        try:
            if proc.status() != psutil.STATUS_ZOMBIE:
                alive.append(proc)
        except psutil.NoSuchProcess:
            pass
    return alive


def wait_gone(procs: list, timeout: float) -> list:
    """Wait up to `timeout` s for `procs` to end; those still running."""
    deadline = time.monotonic() + timeout
    while living(procs) and time.monotonic() < deadline:
        time.sleep(0.05)
    return living(procs)


def kill_all(procs: list) -> None:
    """SIGKILL what is left of `procs` (by pid, the test's own children only)."""
    for proc in living(procs):
        try:
            proc.kill()
        except psutil.NoSuchProcess:
            pass


def domain_of(procs: list) -> int:
    """The ROS domain a trial's processes run in, from their environment."""
    domains = {int(p.environ()['ROS_DOMAIN_ID']) for p in procs}
    assert len(domains) == 1, domains
    return domains.pop()


def domain_leased(domain_id: int) -> bool:
    """Whether some process holds the lease of `domain_id` (its lock file is locked)."""
    fd = os.open(LOCK_DIR / f'{domain_id}.lock', os.O_CREAT | os.O_RDWR, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)          # closing also drops the lock if this probe took it
    return False
