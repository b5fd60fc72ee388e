"""The six controller states of the complete state model (source 3.4.2.2, Figure 3.6).

The values equal the constants of swarm_interfaces/msg/ControllerStatus.msg, so a status byte
from a bag converts with State(value).
"""

from enum import IntEnum


class State(IntEnum):
    FORWARD_EXPLORER = 0
    BACKWARD_EXPLORER = 1
    CHAIN_MEMBER_LAST = 2
    CHAIN_MEMBER_NOT_LAST = 3
    LOST_CHAIN = 4
    LOST_ROBOTS = 5

    @property
    def is_explorer(self) -> bool:
        return is_explorer(self)

    @property
    def is_member(self) -> bool:
        return is_member(self)

    @property
    def is_lost(self) -> bool:
        return is_lost(self)


def is_explorer(state: int) -> bool:
    """Main state explorer (also for a raw ControllerStatus.state byte)."""
    return state in (State.FORWARD_EXPLORER, State.BACKWARD_EXPLORER)


def is_member(state: int) -> bool:
    """Main state chain-member."""
    return state in (State.CHAIN_MEMBER_LAST, State.CHAIN_MEMBER_NOT_LAST)


def is_lost(state: int) -> bool:
    """Main state lost."""
    return state in (State.LOST_CHAIN, State.LOST_ROBOTS)
