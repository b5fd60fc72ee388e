"""Removal of the shared-memory segments that Fast DDS processes leave behind when killed.

Fast DDS's shared-memory transport keeps its ports and buffers as files in /dev/shm, each with
a `<name>_el` lock file that its live owner holds locked (flock). A process killed with SIGKILL
(a crashed controller, a test that kills one, an interrupted trial's last resort) leaves both
behind. Port numbers are reused by every new process (from 7000 up, whatever the domain), and
a new process that pushes into a left-over port may block for good in Fast DDS 2.14
(`SharedMemManager::Port::regenerate_port` waiting on the dead owner's interprocess mutex):
its node then never finishes creating its publishers. Measured here with 50 controller
processes: 4 of 9 start-ups had 1-3 processes hung that way with 1,251 left-over segments, none
in 4 after removing them. This does what `fastdds shm clean` does, without the Fast DDS tools.
"""

import fcntl
import os
from pathlib import Path
import time

SHM_DIR = Path('/dev/shm')
#: A lock file younger than this may belong to a process that has not locked it yet [s].
MIN_AGE_S = 30.0


def remove_zombie_segments(directory: Path = SHM_DIR, min_age_s: float = MIN_AGE_S) -> int:
    """Delete every Fast DDS segment whose lock file no live process holds; their number."""
    removed = 0
    now = time.time()
    try:
        locks = list(Path(directory).glob('fastrtps_*_el'))
    except OSError:
        return 0
    for lock in locks:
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
            for path in (lock.with_name(lock.name[:-len('_el')]), lock):
                try:
                    path.unlink()
                except FileNotFoundError:
                    pass
            removed += 1
        finally:
            os.close(fd)
    return removed
