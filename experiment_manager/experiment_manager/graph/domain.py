"""A trial's ROS domain: a leased id, and the environment every process of the trial gets.

The lease is a lock on an open file. Every process of the trial inherits that file, so the lock
is held until the last of them has exited, whatever becomes of the manager: no later trial is
given the domain while anything of this one still runs in it.
"""

from dataclasses import dataclass
import os
import sys

from experiment_manager.ros_domain import (
    DomainLease, lease_domain, local_ros_env, LOCALHOST_PEER_RANGE, write_peers_profile)
from experiment_manager.graph.files import TrialFiles


@dataclass
class TrialDomain:
    lease: DomainLease
    env: dict            # the environment of every process of the trial

    @property
    def domain_id(self) -> int:
        return self.lease.domain_id

    @property
    def lease_fd(self) -> int:
        """The lease's file descriptor, for the trial's processes to inherit."""
        return self.lease.fd

    def release(self) -> None:
        """This process's share of the lease; the processes it started keep theirs."""
        self.lease.release()


def lease_trial_domain(files: TrialFiles, participants: int) -> TrialDomain:
    """Lease a domain for `participants` ROS processes (the manager included), discovery kept
    on loopback with a peers profile that lists all of them."""
    # More processes than rmw_fastrtps' loopback peer range would not all find each other.
    if participants > LOCALHOST_PEER_RANGE and os.environ.get('FASTRTPS_DEFAULT_PROFILES_FILE'):
        print(f'experiment: {participants} ROS processes with your own '
              f'FASTRTPS_DEFAULT_PROFILES_FILE: unless it lists their discovery peers, some '
              f'will not find each other on loopback', file=sys.stderr)
    lease = lease_domain()
    try:
        env = local_ros_env(lease.domain_id, peers_profile=write_peers_profile(
            files.peers_profile, lease.domain_id, participants))
    except BaseException:
        lease.release()
        raise
    return TrialDomain(lease, env)
