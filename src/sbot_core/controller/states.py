"""The six controller states of the complete state model (source 3.4.2.2, Figure 3.6), and the
conditions that move a robot between them (Tables 3.1 and 3.2).

The values equal the constants of swarm_interfaces/msg/ControllerStatus.msg, so a status byte
from a bag converts with State(value) and its `condition` byte with Condition(value).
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


class Condition(IntEnum):
    """Why a robot entered its state at a step: the source's conditions 1-9, and one of ours.

    ControllerStatus.condition carries it; NONE when the state did not change.
    """

    NONE = 0
    JOINED = 1              # P_expl->chain, exactly one chain-member detected (lit up)
    LEFT = 2                # P_chain->expl, only the previous chain colour detected
    MERGED = 3              # a same-colour member nearer than d_merge, clockwise
    CHAIN_SEEN = 4          # lost: a chain-member detected
    LOST_CHAIN = 5          # no chain-member, but another robot detected
    LOST_ROBOTS = 6         # no robot detected
    NEXT_SEEN = 7           # next chain colour detected: not last
    NEXT_NOT_SEEN = 8       # next chain colour not detected: last
    NEST_SEEN = 9           # backward-explorer sees the nest: forward
    LINK_LOST = 10          # not in the source: no link to the predecessor for t_orphan
