"""A trial's processes die with their manager, however it ends, and keep its domain leased for
as long as they live; plain processes stand in for the ROS ones."""

import os
import signal
import subprocess
import sys
import time

import psutil

from experiment_manager.graph.launcher import DEATHSIG

from helpers.trial_process import domain_leased, living, wait_gone

#: A manager: leases a domain, starts one child through the Launcher, prints the domain id and
#: the child's pid, and waits to be killed.
MANAGER = '''
import os, sys, time
from pathlib import Path
from experiment_manager.graph.files import TrialFiles
from experiment_manager.graph.launcher import Launcher
from experiment_manager.graph.processes import ProcessSpec
from experiment_manager.ros_domain import lease_domain
folder, death_signal, child = Path(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
lease = lease_domain()
launcher = Launcher(dict(os.environ), TrialFiles(folder / 'bag', folder), lease.fd)
proc = launcher.start(ProcessSpec('child', 'recorder', None, sys.executable,
                                  arguments=('-c', child, str(folder)),
                                  death_signal=death_signal))
print(lease.domain_id, proc.pid, flush=True)
time.sleep(600)
'''

#: A child that, on SIGTERM, takes a second to finish what it writes (as the recorder closes
#: its bag), then exits.
CHILD = '''
import signal, sys, time
from pathlib import Path
folder = Path(sys.argv[1])
def finish(signum, frame):
    time.sleep(1.0)
    (folder / 'finished').write_text('yes')
    sys.exit(0)
signal.signal(signal.SIGTERM, finish)
(folder / 'ready').write_text('yes')
while True:
    time.sleep(1.0)
'''


def _start_manager(tmp_path, death_signal: int):
    manager = subprocess.Popen([sys.executable, '-c', MANAGER, str(tmp_path),
                                str(int(death_signal)), CHILD], stdout=subprocess.PIPE,
                               text=True)
    domain, pid = map(int, manager.stdout.readline().split())
    child = psutil.Process(pid)
    deadline = time.monotonic() + 30
    while not (tmp_path / 'ready').exists():
        assert time.monotonic() < deadline and manager.poll() is None, 'the child never ran'
        time.sleep(0.02)
    return manager, child, domain


def test_a_killed_manager_takes_its_children_with_it(tmp_path):
    manager, child, domain = _start_manager(tmp_path, signal.SIGKILL)
    try:
        assert domain_leased(domain)
        manager.kill()
        manager.wait(10)
        assert not wait_gone([child], timeout=5.0), 'the child outlived its manager'
        deadline = time.monotonic() + 5.0
        while domain_leased(domain) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not domain_leased(domain)
        assert not (tmp_path / 'finished').exists()
    finally:
        manager.kill()
        if living([child]):
            child.kill()


def test_a_child_told_to_finish_keeps_the_domain_until_it_has(tmp_path):
    manager, child, domain = _start_manager(tmp_path, signal.SIGTERM)
    try:
        manager.kill()
        manager.wait(10)
        # The child is finishing (a second): its manager is gone, the domain is still its.
        assert living([child]) and domain_leased(domain)
        assert not wait_gone([child], timeout=10.0)
        assert (tmp_path / 'finished').read_text() == 'yes'
        deadline = time.monotonic() + 5.0
        while domain_leased(domain) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not domain_leased(domain)
    finally:
        manager.kill()
        if living([child]):
            child.kill()


def test_the_wrapper_runs_nothing_once_its_parent_is_gone():
    # Parent pid 1 is not the caller: as if the parent had died before the signal was armed.
    started = time.monotonic()
    out = subprocess.run([sys.executable, '-I', '-S', str(DEATHSIG), str(int(signal.SIGKILL)),
                          '1', 'sleep', '30'], timeout=20)
    assert out.returncode == 1 and time.monotonic() - started < 10


def test_the_wrapper_becomes_the_command():
    """Same pid, so the manager stops, waits for and signals the command itself."""
    proc = subprocess.Popen([sys.executable, '-I', '-S', str(DEATHSIG),
                             str(int(signal.SIGKILL)), str(os.getpid()),
                             'sh', '-c', 'echo $$; exit 3'], stdout=subprocess.PIPE, text=True)
    out, _ = proc.communicate(timeout=20)
    assert proc.returncode == 3 and int(out) == proc.pid
