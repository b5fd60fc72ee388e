"""The behaviours active in each state and their sum (source 3.4.3): the desired-motion vector
F_res of a robot in the robot frame, eq. 3.4 for explorers, 3.8-3.11 for chain-members, 3.12 for
lost robots. The behaviours themselves are in behaviours.py.
"""

from sbot_core import colours
from sbot_core.controller.behaviours import (
    adjust_angle, adjust_distance, adjust_distance_lost, avoid_collisions, merge,
    move_perpendicular, Vec2, weighted_sum, ZERO)
from sbot_core.controller.chain_choice import choose_member
from sbot_core.controller.params import ControllerParams
from sbot_core.controller.perception import Perception
from sbot_core.controller.states import is_member, State
from sbot_core.controller.transitions import ControllerState, JOIN_MARGIN


def motion_vector(state: ControllerState, perception: Perception,
                  params: ControllerParams) -> Vec2:
    """F_res of the active behaviours of the (new) state, robot frame (source 3.4.3)."""
    if is_member(state.state):
        return _member_vector(state, perception, params)
    if state.state == State.LOST_ROBOTS:
        return ZERO                                       # waits for robots (3.4.3.3)
    f_ac = avoid_collisions(perception.prox_angles, perception.prox_activations)  # eq. 3.3
    if state.state == State.LOST_CHAIN:
        # Eq. 3.12 (sign: docs/design.md#deviations), weighted by the adjust distance gain g_ad.
        f_ad = adjust_distance_lost(((o.distance, o.bearing) for o in perception.robots()),
                                    params.d_lost, params.d_camera)
        return weighted_sum((params.g_ad, f_ad), (params.g_ac, f_ac))
    if state.joining is not None:
        target = perception.closest(state.joining)
        if target is not None:
            # Positioning before lighting up: back away to d_chain or more (3.4.3.2).
            f_ad = adjust_distance(target.distance, target.bearing,
                                   params.d_chain + JOIN_MARGIN, params.d_camera)
            return weighted_sum((params.g_ad, f_ad), (params.g_ac, f_ac))
    chosen = choose_member(perception.members(),
                           forward=state.state == State.FORWARD_EXPLORER)   # Figure 3.7
    if chosen is None:
        return weighted_sum((params.g_ac, f_ac))          # just released, no member in sight
    f_ad = adjust_distance(chosen.distance, chosen.bearing, params.d_expl,
                           params.d_camera)               # eq. 3.1, docs/design.md#deviations
    f_mp = move_perpendicular(chosen.bearing)             # eq. 3.2
    return weighted_sum((params.g_ad, f_ad), (params.g_mp, f_mp), (params.g_ac, f_ac))  # 3.4


def _member_vector(state: ControllerState, perception: Perception,
                   params: ControllerParams) -> Vec2:
    if params.strategy == 'static':
        return ZERO                                       # static members never move
    predecessor = perception.closest(state.prev_colour)
    if predecessor is None:
        return ZERO                                       # no reference point: remain still
    f_ad = adjust_distance(predecessor.distance, predecessor.bearing, params.d_chain,
                           params.d_camera)               # eq. 3.5, docs/design.md#deviations
    f_ac = avoid_collisions(perception.prox_angles, perception.prox_activations)  # eq. 3.3
    terms = [(params.g_ad, f_ad), (params.g_ac, f_ac)]
    counterpart = perception.closest(state.colour)
    if counterpart is not None:
        terms.append((params.g_merge, merge(counterpart.distance, counterpart.bearing,
                                            params.d_camera)))   # eq. 3.7
    if state.state == State.CHAIN_MEMBER_NOT_LAST:
        following = perception.closest(colours.successor(state.colour))
        if following is not None:
            terms.append((params.g_al, adjust_angle(predecessor.bearing,
                                                    following.bearing)))  # eq. 3.6, 3.9, 3.11
    elif params.strategy == 'moving' and not perception.sees(colours.WHITE):
        # Eq. 3.10: only a last member that sees no explorer can be sure it is the last.
        terms.append((params.g_mp_moving, move_perpendicular(predecessor.bearing)))
    return weighted_sum(*terms)                           # eq. 3.8-3.11
