"""The chain-formation controller of source 3.4: state transitions, behaviours, wheel command.

`control_step` is a pure function of (state, perception, one uniform draw, parameters), so the
ROS node, the headless runner and any batch engine compute identical steps. `Controller` is
the thin stateful wrapper around it: it owns the robot's random generator, validates readings
and never raises on bad input (SPEC section 5).

Per step: first the transitions (conditions 1-9, Tables 3.1/3.2) from the previous state and
the current perception, then the behaviours of the new state (3.4.3), then the motor function
(3.4.3.4). At most one main-state transition happens per step; sub-state changes (conditions
7/8/9) are evaluated in the same step.
"""

from dataclasses import dataclass
import math
import struct
from typing import NamedTuple

import numpy as np

from sbot_core import _control, colours
from sbot_core.behaviours import (
    ZERO, Vec2, adjust_angle, adjust_distance, adjust_distance_lost, avoid_collisions, merge,
    move_perpendicular, weighted_sum)
from sbot_core.chain_choice import choose_member
from sbot_core.motor import motor_control
from sbot_core.params import ControllerParams, STRATEGIES
from sbot_core.perception import Perception, normalise_angle
from sbot_core.readings import CAMERA_ANGLE_INCREMENT, CameraReading, ProximityReading, \
    WheelCommand
from sbot_core.states import Condition, State, is_lost, is_member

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


class StepResult(NamedTuple):
    """What control_step decides: the new state, the wheels, the LED, and why the state changed."""

    state: ControllerState
    command: WheelCommand
    colour: int                    # LedColour to show
    condition: Condition           # of the transition into state.state; NONE if unchanged


def control_step(state: ControllerState, perception: Perception, u: float,
                 params: ControllerParams) -> StepResult:
    """One control step.

    u is one uniform draw in [0, 1) per step; every probabilistic event (condition 1 or 2, at
    most one of which can apply in a step) compares it with its probability.
    """
    new, condition = transition(state, perception, u, params)
    command = motor_control(motion_vector(new, perception, params), params.v_max)
    return StepResult(new, command, new.colour, condition)


# --- transitions ---------------------------------------------------------------------------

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
    """Light up as the successor of the joined member (source 3.4.1, SPEC section 5)."""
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
    # A member that sees the prey never leaves: neither condition 2 nor condition 3 (it is
    # the end of the path the swarm is looking for; SPEC section 5, source 3.4.1).
    if not perception.sees(colours.PREY):
        if merge_releases(state, perception, params):
            return released, Condition.MERGED                           # condition 3
        if only_predecessor_seen(state, perception) and u < params.p_chain_to_expl:
            return released, Condition.LEFT                             # condition 2
        if unseen >= params.orphan_steps:
            # Not in the source: a member without a link to its predecessor for t_orphan is
            # cut off from the nest for good, and a lit member there would only mislead
            # explorers; it leaves as a released robot does (README, deviations).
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
    SPEC section 4) and is seen clockwise from the predecessor, i.e. the signed angle from the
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


# --- behaviours ----------------------------------------------------------------------------

def motion_vector(state: ControllerState, perception: Perception,
                  params: ControllerParams) -> Vec2:
    """F_res of the active behaviours of the (new) state, robot frame (source 3.4.3)."""
    if is_member(state.state):
        return _member_vector(state, perception, params)
    if state.state == State.LOST_ROBOTS:
        return ZERO                                       # waits for robots (3.4.3.3)
    f_ac = avoid_collisions(perception.prox_angles, perception.prox_activations)  # eq. 3.3
    if state.state == State.LOST_CHAIN:
        # Eq. 3.12 (sign as in SPEC section 5), weighted by the adjust distance gain g_ad.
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
                           params.d_camera)               # eq. 3.1 (sign: SPEC section 5)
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
                           params.d_camera)               # eq. 3.5 (sign: SPEC section 5)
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


# --- stateful wrapper ----------------------------------------------------------------------

class ControlOutput(NamedTuple):
    """A control step's answer (a NamedTuple: every robot builds one per step)."""

    command: WheelCommand
    colour: int                    # LedColour to show
    state: State
    fault: str | None = None       # why the wheels were stopped, None on a normal step
    step: int = 0                  # the step of the CameraScan this answers
    #: The condition of the transition into `state` at this step; NONE when it did not change.
    condition: Condition = Condition.NONE


#: Uniform draws taken from a robot's generator at a time: Generator.random(n) yields the same
#: numbers as n calls of Generator.random(), in a fraction of the time.
DRAW_BATCH = 256

_NO_COLOUR = -1     # None in a packed state
#: ControllerParams fields after the strategy's index, in the order of _control.c's cparams.
_PACKED_FIELDS = ('p_expl_to_chain', 'p_chain_to_expl', 'r_sbot', 'd_camera', 'd_chain',
                  'd_expl', 'd_lost', 'd_merge', 'v_max', 'g_ad', 'g_mp', 'g_mp_moving', 'g_ac',
                  'g_al', 'g_merge')
#: Derived values packed after the fields (see packed_params).
_PACKED_DERIVED = ('orphan_steps',)
_PACKED_PARAMS = struct.Struct(f'{1 + len(_PACKED_FIELDS) + len(_PACKED_DERIVED)}d')
_EXPECTED_INCREMENT = float(CAMERA_ANGLE_INCREMENT)   # [rad] CameraReading.validate's default


def packed_params(params: ControllerParams) -> bytes:
    """The parameters as _control.step takes them (float64, strategy as its index, then the
    fields, then the derived values, t_orphan as whole steps)."""
    return _PACKED_PARAMS.pack(float(STRATEGIES.index(params.strategy)),
                               *(float(getattr(params, name))
                                 for name in _PACKED_FIELDS + _PACKED_DERIVED))


PackedState = tuple[int, int, int, int, int, int]


def packed_state(state: ControllerState) -> PackedState:
    """A ControllerState as _control.step takes it: six ints in field order, -1 for None."""
    return (int(state.state), int(state.colour),
            _NO_COLOUR if state.prev_colour is None else int(state.prev_colour),
            _NO_COLOUR if state.joining is None else int(state.joining),
            int(state.explorer_state_before_lost), int(state.unlinked_steps))


def unpacked_state(packed: PackedState) -> ControllerState:
    state, colour, prev_colour, joining, before_lost, unseen = packed
    return ControllerState(State(state), colour,
                           None if prev_colour == _NO_COLOUR else prev_colour,
                           None if joining == _NO_COLOUR else joining, State(before_lost),
                           unseen)


_CONDITIONS = tuple(Condition)     # by value: Condition(k) without the enum lookup


class Controller:
    """One robot's controller: its state, its random generator, and input checking.

    Exactly one uniform draw is used per step with valid input; a step with invalid input
    uses none, so a rejected message does not shift the robot's random sequence. The draws
    are taken from `rng` DRAW_BATCH at a time (the same sequence).

    `step` runs the compiled control step (_control.c); `step_reference` is its definition in
    Python, which `step` falls back to for whatever the compiled step declines (malformed
    input, whose error only the Python names; other array types; a one-colour ring). The tests
    hold the two bit-identical.
    """

    def __init__(self, params: ControllerParams | None = None, seed: int = 0) -> None:
        self.params = params if params is not None else ControllerParams()
        self.rng = np.random.default_rng(seed)
        self._draws: list[float] = []
        self._next_draw = 0
        self.state = ControllerState()

    @property
    def params(self) -> ControllerParams:
        return self._params

    @params.setter
    def params(self, params: ControllerParams) -> None:
        self._params = params
        self._packed_params = packed_params(params)

    @property
    def state(self) -> ControllerState:
        return self._state

    @state.setter
    def state(self, state: ControllerState) -> None:
        self._state = state
        self._packed_state = packed_state(state)

    def _peek_draw(self) -> float:
        """This step's uniform draw in [0, 1), not yet used (_use_draw)."""
        if self._next_draw == len(self._draws):
            self._draws = self.rng.random(DRAW_BATCH).tolist()
            self._next_draw = 0
        return self._draws[self._next_draw]

    def _use_draw(self) -> float:
        u = self._peek_draw()
        self._next_draw += 1
        return u

    def step(self, camera: CameraReading, proximity: ProximityReading) -> ControlOutput:
        try:
            taken = _control.step(
                self._packed_state, camera.ranges, camera.colours, camera.angle_min,
                camera.angle_increment, camera.range_max, _EXPECTED_INCREMENT,
                proximity.angles, proximity.activations, self._peek_draw(),
                self._packed_params)
        except AttributeError:      # not a reading at all: the reference names the fault
            taken = None
        if taken is None:
            return self.step_reference(camera, proximity)
        self._next_draw += 1
        packed, left, right, condition = taken
        if packed is not self._packed_state:
            self._state = unpacked_state(packed)
            self._packed_state = packed
        state = self._state
        return ControlOutput(WheelCommand(left, right), state.colour, state.state, None,
                             getattr(camera, 'step', 0), _CONDITIONS[condition])

    def step_reference(self, camera: CameraReading, proximity: ProximityReading
                       ) -> ControlOutput:
        """`step` in Python: validate, perceive, control_step."""
        step = getattr(camera, 'step', 0)
        try:
            camera.validate()
            proximity.validate()
            perception = Perception.from_readings(camera, proximity)
        except Exception as exc:   # noqa: BLE001 - the controller never crashes on input
            return self.fault(f'{type(exc).__name__}: {exc}', step)
        u = self._use_draw()
        self.state, command, colour, condition = control_step(self.state, perception, u,
                                                              self.params)
        return ControlOutput(command, colour, self.state.state, None, step, condition)

    def fault(self, reason: str, step: int = 0) -> ControlOutput:
        """Stop the wheels and keep the state, e.g. on stale or malformed input."""
        return ControlOutput(WheelCommand.stop(), self.state.colour, self.state.state, reason,
                             step)
