"""The complete state model (source 3.4.2, Figure 3.6): how a robot's state follows from its
last state and this step's perception, conditions 1-9 of Tables 3.1 and 3.2, and condition 10
(link lost), which is not in the source (docs/design.md#deviations).

At most one main-state transition happens per step; the sub-state changes (conditions 7, 8, 9)
are evaluated in the same step.
"""

from dataclasses import dataclass
import math

from sbot_core import colours
from sbot_core.controller.params import ControllerParams
from sbot_core.controller.perception import normalise_angle, Perception
from sbot_core.controller.states import Condition, is_lost, is_member, State

#: [m] While joining, an explorer backs away towards d_chain + JOIN_MARGIN and lights up once
#: it is at d_chain or more (source 3.4.3.2, static strategy). Adjust distance slows down
#: linearly near its target, so aiming exactly at d_chain would never reach it without noise.
JOIN_MARGIN = 0.01
#: [rad] A member whose next member is seen nearer than this to its previous one, in bearing, is
#: folded back on itself: no link (linked_to_chain).
FOLD_ANGLE = 0.5 * math.pi


@dataclass(frozen=True)
class ControllerState:
    """Everything a robot remembers between two control steps."""

    state: State = State.FORWARD_EXPLORER
    colour: int = colours.WHITE          # LedColour it shows: WHITE unless a chain-member
    #: Members only: colour of the member it joined (its predecessor), e.g. NEST for a BLUE
    #: member next to the nest, RED for a BLUE member after a RED one.
    prev_colour: int | None = None
    #: Explorers only: colour of the member it is positioning itself against (condition 1
    #: fired) before lighting up; None when not joining.
    joining: int | None = None
    #: Lost states only: the explorer sub-state to return to on condition 4.
    explorer_state_before_lost: State = State.FORWARD_EXPLORER
    #: Members only: consecutive steps without a link to the predecessor (see linked_to_chain)
    #: [steps]; condition 10 at t_orphan.
    unlinked_steps: int = 0


def transition(state: ControllerState, perception: Perception, u: float,
               params: ControllerParams) -> tuple[ControllerState, Condition]:
    """The state after this step's perception, and the condition that led there (1-10)."""
    if is_member(state.state):
        return _member_transition(state, perception, u, params)
    if is_lost(state.state):
        return _lost_transition(state, perception)
    return _explorer_transition(state, perception, u, params)


def _lost(explorer_state: State, perception: Perception) -> tuple[ControllerState, Condition]:
    if perception.robots():       # condition 5: no chain-member but another robot
        return ControllerState(State.LOST_CHAIN, explorer_state_before_lost=explorer_state), \
            Condition.LOST_CHAIN
    # Condition 6: no robot (and no nest).
    return ControllerState(State.LOST_ROBOTS, explorer_state_before_lost=explorer_state), \
        Condition.LOST_ROBOTS


def _explorer_transition(state: ControllerState, perception: Perception, u: float,
                         params: ControllerParams) -> tuple[ControllerState, Condition]:
    members = perception.members()
    if not members:
        return _lost(state.state, perception)             # conditions 5, 6
    explorer = state.state
    condition = Condition.NONE
    if explorer == State.BACKWARD_EXPLORER and perception.sees(colours.NEST):
        explorer = State.FORWARD_EXPLORER                 # condition 9
        condition = Condition.NEST_SEEN
    joining = state.joining
    target = None
    if joining is not None:
        target = perception.closest(joining)
        if target is None:
            joining = None                                # target out of sight: abandon
    elif explorer == State.FORWARD_EXPLORER and len(members) == 1 \
            and u < params.p_expl_to_chain:
        # Condition 1 is a forward-explorer's: a robot that has just left a chain moves back
        # to the nest first (source 3.4.2.2, 4.2.2).
        target = members[0]
        joining = target.colour
    if target is not None and target.distance >= params.d_chain:
        # In position (3.4.3.2): it connects only if condition 1 still holds, exactly one
        # chain-member in view. Otherwise it would light up beside another member (a loop, a
        # merge, a second successor of the same colour); it gives the join up instead.
        if len(members) == 1:
            return _become_member(target.colour, perception), Condition.JOINED
        joining = None
    if explorer is state.state and joining == state.joining and state.colour == colours.WHITE \
            and state.prev_colour is None and state.unlinked_steps == 0 \
            and state.explorer_state_before_lost is State.FORWARD_EXPLORER:
        return state, condition   # what the line below would build (states are frozen)
    return ControllerState(explorer, joining=joining), condition


def _become_member(target_colour: int, perception: Perception) -> ControllerState:
    """Light up as the successor of the joined member (source 3.4.1, docs/design.md#controller)."""
    own = colours.successor(target_colour)
    return ControllerState(_member_sub_state(own, perception)[0], own, prev_colour=target_colour)


def _member_sub_state(own: int, perception: Perception) -> tuple[State, Condition]:
    if perception.sees(colours.successor(own)):
        return State.CHAIN_MEMBER_NOT_LAST, Condition.NEXT_SEEN         # condition 7
    return State.CHAIN_MEMBER_LAST, Condition.NEXT_NOT_SEEN             # condition 8


def _lost_transition(state: ControllerState, perception: Perception
                     ) -> tuple[ControllerState, Condition]:
    if perception.members():
        return ControllerState(state.explorer_state_before_lost), Condition.CHAIN_SEEN  # 4
    new, condition = _lost(state.explorer_state_before_lost, perception)  # conditions 5, 6
    if new.state is state.state:
        return state, Condition.NONE
    return new, condition


def _member_transition(state: ControllerState, perception: Perception, u: float,
                       params: ControllerParams) -> tuple[ControllerState, Condition]:
    released = ControllerState(State.BACKWARD_EXPLORER)
    unseen = 0 if linked_to_chain(state, perception) else state.unlinked_steps + 1
    # A member that sees the prey leaves by neither condition 2 nor condition 3 (it is the
    # end of the path the swarm is looking for; docs/design.md#controller, source 3.4.1).
    if not perception.sees(colours.PREY):
        if merge_releases(state, perception, params):
            return released, Condition.MERGED                           # condition 3
        if only_predecessor_seen(state, perception) and u < params.p_chain_to_expl:
            return released, Condition.LEFT                             # condition 2
    if unseen >= params.orphan_steps:
        # Not in the source: a member without a link to its predecessor for t_orphan is cut
        # off from the nest for good, and a lit member there would only mislead explorers; it
        # leaves as a released robot does, the prey in view or not: cut off, it is no path to
        # the prey either (docs/design.md#deviations).
        return released, Condition.LINK_LOST
    sub_state, condition = _member_sub_state(state.colour, perception)   # conditions 7, 8
    if sub_state is state.state:
        if unseen == state.unlinked_steps:
            return state, Condition.NONE   # unchanged (states are frozen, so it can be kept)
        condition = Condition.NONE
    return ControllerState(sub_state, state.colour, state.prev_colour, state.joining,
                           state.explorer_state_before_lost, unseen), condition


def merge_releases(state: ControllerState, perception: Perception,
                   params: ControllerParams) -> bool:
    """Condition 3: the closest same-colour member is nearer than d_merge (gap d - r_sbot,
    docs/design.md#geometry) and is seen clockwise from the predecessor, i.e. the signed angle
    from the
    predecessor's bearing to the counterpart's, in (-pi, pi], is negative (Figure 3.11).
    Without a perceived predecessor there is no reference, so the member does not release.
    Both are sightings (Perception.closest_sighted): a member touched by an explorer would
    otherwise leave whenever one of the explorer's bearings is misread as its own colour.
    """
    counterpart = perception.closest_sighted(state.colour)
    if counterpart is None or counterpart.distance - params.r_sbot >= params.d_merge:
        return False
    predecessor = perception.closest_sighted(state.prev_colour)
    if predecessor is None:
        return False
    return normalise_angle(counterpart.bearing - predecessor.bearing) < 0.0


def linked_to_chain(state: ControllerState, perception: Perception) -> bool:
    """Whether a member holds a link to its predecessor this step (not in the source; the
    count of steps without one is condition 10's).

    A link is a sighting of the predecessor colour (Perception.closest_sighted: in a crowd of
    explorers one misread bearing shows that colour every few steps) with the chain not folded
    back at this member: a next member in view less than a right angle from the previous one
    means a loop closed on itself, which no rule of the source opens again (a ring of members
    each seeing its predecessor, cut off from the nest).
    """
    predecessor = perception.closest_sighted(state.prev_colour)
    if predecessor is None:
        return False
    following = perception.closest_sighted(colours.successor(state.colour))
    return following is None or \
        abs(normalise_angle(following.bearing - predecessor.bearing)) >= FOLD_ANGLE


def only_predecessor_seen(state: ControllerState, perception: Perception) -> bool:
    """Condition 2's perception part: the predecessor colour is seen, and nothing else that is
    a robot or the prey (the nest is neither, so it may be seen too)."""
    seen = perception.colours_seen()
    return state.prev_colour in seen and seen <= {state.prev_colour, colours.NEST}
