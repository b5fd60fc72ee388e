"""Loopback discovery of more processes than rmw_fastrtps' LOCALHOST peer range (32).

Holding the discovery ports of participant ids 0..33 in a domain makes the next two processes
take ids 34 and 35, beyond the range each announces itself to: the set-up of a 50-robot trial
with one process per controller, in two processes instead of fifty.
"""

import os
from pathlib import Path
import socket
import subprocess
import sys

import pytest

from experiment_manager.ros_domain import (
    discovery_port, LOCALHOST_PEER_RANGE, local_ros_env, write_peers_profile)

pytestmark = [pytest.mark.ros, pytest.mark.slow]

PEER = Path(__file__).resolve().parents[1] / 'helpers' / 'discovery_peer.py'


@pytest.fixture
def low_ids_taken(ros_domain):
    """Bind the discovery and user ports of participant ids 0..LOCALHOST_PEER_RANGE + 1."""
    socks = []
    try:
        for pid in range(LOCALHOST_PEER_RANGE + 2):
            for offset in (0, 1):
                s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                s.bind(('0.0.0.0', discovery_port(ros_domain, pid) + offset))
                socks.append(s)
        yield ros_domain
    finally:
        for s in socks:
            s.close()


def _pair_matches(env: dict, timeout_s: float) -> bool:
    procs = [subprocess.Popen([sys.executable, str(PEER), role, str(timeout_s)], env=env,
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for role in ('pub', 'sub')]
    codes = [p.wait(timeout=timeout_s + 60) for p in procs]
    for p, code in zip(procs, codes):
        assert code in (0, 3), p.stderr.read()
    return codes == [0, 0]


def test_processes_beyond_the_peer_range_find_each_other_with_the_trial_profile(
        low_ids_taken, tmp_path):
    base = dict(os.environ)
    base.pop('FASTRTPS_DEFAULT_PROFILES_FILE', None)
    # Without the profile they do not (the trap itself; if a newer rmw widens its range, this
    # part fails and the profile may be retired).
    assert not _pair_matches(local_ros_env(low_ids_taken, base), timeout_s=8.0)
    profile = write_peers_profile(tmp_path / 'peers.xml', low_ids_taken, participants=40)
    env = local_ros_env(low_ids_taken, base, peers_profile=profile)
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(profile)
    assert _pair_matches(env, timeout_s=30.0)
