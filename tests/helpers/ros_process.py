"""Start workspace executables as real processes, as `ros2 run` would, and stop them cleanly."""

import os
from pathlib import Path
import signal
import subprocess
import time

REPO = Path(__file__).resolve().parents[2]
INSTALL = REPO / 'install'


def executable(package: str, name: str) -> Path:
    """Where `ros2 run PACKAGE NAME` finds the executable (install/<pkg>/lib/<pkg>/<exe>)."""
    return INSTALL / package / 'lib' / package / name


def start(cmd: list, env: dict | None = None, log_path: Path | None = None) -> subprocess.Popen:
    env = dict(os.environ if env is None else env)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    out = open(log_path, 'w') if log_path else subprocess.DEVNULL
    return subprocess.Popen([str(c) for c in cmd], env=env, stdout=out,
                            stderr=subprocess.STDOUT, start_new_session=True)


def stop(proc: subprocess.Popen, timeout: float = 10.0) -> int:
    """SIGINT (Ctrl-C), then SIGKILL if it does not end in time; returns the exit code."""
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)
        try:
            proc.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)
    return proc.returncode


def stop_cleanly(proc: subprocess.Popen, log: Path, probe=None) -> None:
    """Stop the node under test first (nothing is left running if closing the probe fails),
    then close the test's probe; the node must have exited 0 and logged no traceback."""
    code = stop(proc)
    if probe is not None:
        probe.close()
    text = log.read_text()
    assert code == 0, text
    assert 'Traceback' not in text, text


def wait_for(predicate, timeout: float, spin=None, interval: float = 0.02) -> bool:
    """Spin (a callable taking a timeout) until predicate() holds or the timeout passes."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        if spin is not None:
            spin(interval)
        else:
            time.sleep(interval)
    return predicate()
