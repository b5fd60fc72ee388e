"""ROS domain ids for concurrent trials and tests on one machine (SPEC section 8).

Two trials in the same domain would hear each other's topics. Each trial (and each test) takes
a domain id of its own, held by an advisory file lock for as long as it runs, so processes that
allocate concurrently never share one. No ROS import: the id is only put into the environment
of the processes a trial starts.
"""

from dataclasses import dataclass
import fcntl
import os
from pathlib import Path
import tempfile

#: Fast DDS maps a domain id to UDP ports 7400 + 250 * id + ...; ids above 232 overflow 65535.
#: 0 is left to interactive use; the project allocates from this range.
DOMAIN_RANGE = range(101, 233)
LOCK_DIR = Path(tempfile.gettempdir()) / 'sbot_ros_domains'


@dataclass
class DomainLease:
    domain_id: int
    _fd: int

    def release(self) -> None:
        if self._fd >= 0:
            fcntl.flock(self._fd, fcntl.LOCK_UN)
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> 'DomainLease':
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def lease_domain(start: int | None = None) -> DomainLease:
    """Take the first free domain id (from `start`, default a pid-derived offset)."""
    LOCK_DIR.mkdir(parents=True, exist_ok=True)
    ids = list(DOMAIN_RANGE)
    offset = (os.getpid() if start is None else start) % len(ids)
    for k in range(len(ids)):
        domain_id = ids[(offset + k) % len(ids)]
        fd = os.open(LOCK_DIR / f'{domain_id}.lock', os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            continue
        return DomainLease(domain_id, fd)
    raise RuntimeError(f'no free ROS domain id in {DOMAIN_RANGE.start}..{DOMAIN_RANGE.stop - 1}')


def local_ros_env(domain_id: int, base: dict | None = None) -> dict:
    """Environment for a process of a trial: its own domain, discovery on loopback only."""
    env = dict(os.environ if base is None else base)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    env['PYTHONUNBUFFERED'] = '1'
    return env
