"""ROS domain ids for concurrent trials and tests on one machine.

Two trials in the same domain would hear each other's topics. Each trial (and each test) takes
a domain id of its own, held by an advisory file lock for as long as it runs, so processes that
allocate concurrently never share one. The processes a trial starts inherit the locked file and
hold the lock with it, so the id stays taken until the last of them has exited. No ROS import:
the id is only put into the environment of the processes a trial starts.
The discovery rules: docs/design.md#discovery.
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
#: With ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, rmw_fastrtps (Jazzy) announces a participant on
#: 127.0.0.1 to the discovery ports of participant ids 0..31 only (its UDP transport's
#: maxInitialPeersRange). Two participants (processes) with ids of 32 and above never find each
#: other: a trial of more than about 29 controller processes loses some of them.
LOCALHOST_PEER_RANGE = 32
#: Participants a trial's profile lets find each other beyond its own (ros2 CLI tools, probes).
PEER_HEADROOM = 16


@dataclass
class DomainLease:
    domain_id: int
    _fd: int

    @property
    def fd(self) -> int:
        """The locked file's descriptor: a process that inherits it shares the lease."""
        return self._fd

    def release(self) -> None:
        """Close this process's descriptor. Not an unlock, which would end the lease for every
        process sharing it: the lock goes with the last descriptor closed."""
        if self._fd >= 0:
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


def discovery_port(domain_id: int, participant_id: int) -> int:
    """A participant's unicast discovery (metatraffic) port, RTPS 2.2 section 9.6.1.1:
    PB + DG * domain + d1 + PG * participant = 7400 + 250 * domain + 10 + 2 * participant."""
    return 7400 + 250 * domain_id + 10 + 2 * participant_id


def write_peers_profile(path: Path, domain_id: int, participants: int) -> Path:
    """A Fast DDS XML profile whose initial peers are the loopback discovery ports of
    participant ids 0..participants + PEER_HEADROOM - 1 of `domain_id`.

    rmw_fastrtps starts from the default profile and adds its own peers, so every process given
    this file (FASTRTPS_DEFAULT_PROFILES_FILE) announces itself to all of a trial's participants
    however many there are, still on 127.0.0.1 only.
    """
    count = max(LOCALHOST_PEER_RANGE, participants + PEER_HEADROOM)
    ports = [discovery_port(domain_id, i) for i in range(count)]
    ports = [port for port in ports if port < 65535]   # the user port is port + 1
    locators = ''.join(
        f'          <locator><udpv4><address>127.0.0.1</address><port>{port}</port></udpv4>'
        '</locator>\n' for port in ports)
    path = Path(path)
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8" ?>\n'
        f'<!-- sbot trial: loopback discovery of {len(ports)} participants in domain '
        f'{domain_id} -->\n'
        '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">\n'
        '  <participant profile_name="sbot_loopback_peers" is_default_profile="true">\n'
        '    <rtps>\n      <builtin>\n        <initialPeersList>\n'
        f'{locators}'
        '        </initialPeersList>\n      </builtin>\n    </rtps>\n  </participant>\n'
        '</profiles>\n')
    return path


def local_ros_env(domain_id: int, base: dict | None = None,
                  peers_profile: Path | None = None) -> dict:
    """Environment for a process of a trial: its own domain, discovery on loopback only.

    `peers_profile` (from `write_peers_profile`) is used unless the environment names a Fast
    DDS profile of its own already: a user's profile is theirs to keep.
    """
    env = dict(os.environ if base is None else base)
    if peers_profile is not None:
        env.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE', str(peers_profile))
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    env['PYTHONUNBUFFERED'] = '1'
    return env
