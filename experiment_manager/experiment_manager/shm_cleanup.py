"""Removal of the shared-memory files that Fast DDS processes leave behind when killed.

Fast DDS's shared-memory transport keeps its ports (`fastrtps_port<N>`, a `sem.` mutex beside
it) and segments (`fastrtps_<16 hex>`) as files in /dev/shm, each with a `_el` lock file that
its live owner holds locked (flock). A process killed with SIGKILL (a crashed controller, a
test that kills one, an interrupted trial's last resort) leaves them all behind: 16-24 files a
process. Port numbers are reused by every new process, and a new process that pushes into a
left-over port may block for good in Fast DDS 2.14 (`SharedMemManager::Port::regenerate_port`
waiting on the dead owner's interprocess mutex): its node then never finishes creating its
publishers. Measured here with 50 controller processes: 4 of 9 start-ups had 1-3 processes
hung that way with 1,251 left-over files, none in 4 after removing them.

For /dev/shm this runs the vendor's tool, `fastdds shm clean` (installed with Fast DDS, in the
venv here and in /opt/ros/jazzy on a stock install). It removes every dead port with its mutex
and every dead segment. What it cannot see is a port or segment file, or a port mutex, whose
lock file is gone (an older clean-up of this project deleted locks but not mutexes); those are
removed here once they are older than a start-up takes. Where the tool is not found, or for
another directory (the tests), this does the tool's work itself.
"""

import fcntl
import os
from pathlib import Path
import re
import shutil
import subprocess
import time

SHM_DIR = Path('/dev/shm')
#: A file younger than this may belong to a process that has not locked its lock yet [s].
MIN_AGE_S = 30.0
_LOCK = re.compile(r'^(fastrtps_(port\d{1,5}|[0-9a-z]{16}))_(el|sl)$')
_FILE = re.compile(r'^(?:sem\.)?(fastrtps_(port\d{1,5}|[0-9a-z]{16}))(_mutex)?$')


def remove_zombie_segments(directory: Path = SHM_DIR, min_age_s: float = MIN_AGE_S) -> int:
    """Remove what dead Fast DDS processes left in `directory`; the number of files removed."""
    directory = Path(directory)
    before = _fastdds_files(directory)
    tool = shutil.which('fastdds')
    if directory == SHM_DIR and tool:
        try:
            subprocess.run([tool, 'shm', 'clean'], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL, timeout=60, check=False)
        except (OSError, subprocess.TimeoutExpired):
            _clean_locked_ones(directory, min_age_s)
    else:
        _clean_locked_ones(directory, min_age_s)
    _clean_lockless_ones(directory, min_age_s)
    return len(before - _fastdds_files(directory))


def _fastdds_files(directory: Path) -> set[str]:
    try:
        return {name for name in os.listdir(directory) if 'fastrtps_' in name}
    except OSError:
        return set()


def _clean_locked_ones(directory: Path, min_age_s: float) -> None:
    """`fastdds shm clean`'s work: each port or segment whose lock no live process holds goes,
    with its lock and (a port) its mutex; a lock younger than min_age_s may not be taken yet
    by a process that is starting, and stays."""
    now = time.time()
    for name in sorted(_fastdds_files(directory)):
        match = _LOCK.match(name)
        if match is None:
            continue
        lock = directory / name
        try:
            if now - lock.stat().st_mtime < min_age_s:
                continue
            fd = os.open(lock, os.O_RDWR)
        except OSError:
            continue                     # gone meanwhile, or not ours to open
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)                 # held: its owner is alive
            continue
        try:
            base = match.group(1)
            for path in (directory / base, directory / f'sem.{base}_mutex', lock):
                _unlink(path)
        finally:
            os.close(fd)


def _clean_lockless_ones(directory: Path, min_age_s: float) -> None:
    """Port and segment files and port mutexes without a lock file, once old enough."""
    names = _fastdds_files(directory)
    locked = {m.group(1) for m in map(_LOCK.match, names) if m}
    now = time.time()
    for name in names:
        match = _FILE.match(name)
        if match is None or match.group(1) in locked:
            continue
        path = directory / name
        try:
            if now - path.stat().st_mtime >= min_age_s:
                _unlink(path)
        except OSError:
            pass


def _unlink(path: Path) -> None:
    try:
        path.unlink()
    except FileNotFoundError:
        pass
