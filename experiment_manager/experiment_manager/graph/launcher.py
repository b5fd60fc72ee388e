"""Starting and stopping the processes of a trial's table.

Each process runs in a process group of its own (stopped as a whole, and out of reach of the
terminal's Ctrl-C, which the manager handles), holds the trial's domain lease, and dies with
the manager: whatever ends the manager, SIGKILL included, every process gets its death signal.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import TextIO

from experiment_manager.graph.files import TrialFiles
from experiment_manager.graph.processes import ProcessSpec

#: Arms the death signal, then execs the process's command (same pid, same process group).
DEATHSIG = Path(__file__).with_name('deathsig.py')


class Launcher:
    """The trial's processes by name, started from the thread that waits for them (a death
    signal goes with the thread that started the process)."""

    def __init__(self, env: dict, files: TrialFiles, lease_fd: int) -> None:
        self.env = env
        self.files = files
        self.lease_fd = lease_fd
        self.procs: dict[str, subprocess.Popen] = {}
        self._logs: list[TextIO] = []

    def start(self, process: ProcessSpec, reason: str | None = None) -> subprocess.Popen:
        """Start `process`; with a reason it is a restart, logged after the earlier output."""
        command = process.command()
        for params in process.files():
            params.write()
        log = open(self.files.log(process.name), 'a' if reason else 'w')
        if reason:
            log.write(f'--- restarted by the experiment manager: {reason}\n')
            log.flush()
        self._logs.append(log)
        wrapper = [sys.executable, '-I', '-S', str(DEATHSIG), str(int(process.death_signal)),
                   str(os.getpid())]
        proc = subprocess.Popen(wrapper + command, env={**self.env, **process.env},
                                stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True, pass_fds=(self.lease_fd,))
        self.procs[process.name] = proc
        return proc

    def cpu_seconds(self, name: str) -> float | None:
        """CPU time [s] the process has used so far; None if it is gone."""
        import psutil
        try:
            times = psutil.Process(self.procs[name].pid).cpu_times()
        except (KeyError, psutil.Error):
            return None
        return times.user + times.system

    def dead(self) -> dict:
        """Name -> exit code of the processes that have ended."""
        return {n: p.returncode for n, p in self.procs.items() if p.poll() is not None}

    def stop(self, names: list, timeout: float = 10.0) -> None:
        """Ctrl-C (SIGINT) to each, then SIGTERM, then SIGKILL of its process group."""
        live = [self.procs[n] for n in names if n in self.procs]
        for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 3.0),
                          (signal.SIGKILL, 3.0)):
            live = [p for p in live if p.poll() is None]
            if not live:
                break
            for p in live:
                try:
                    os.killpg(p.pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + wait
            for p in live:
                try:
                    p.wait(max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass

    def close(self) -> None:
        self.stop(list(self.procs))
        for log in self._logs:
            log.close()
