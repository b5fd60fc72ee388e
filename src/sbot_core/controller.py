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
from sbot_core.states import State, is_lost, is_member

#: [m] While joining, an explorer backs away towards d_chain + JOIN_MARGIN and lights up once
#: it is at d_chain or more (source 3.4.3.2, static strategy). Adjust distance slows down
#: linearly near its target, so aiming exactly at d_chain would never reach it without noise.
JOIN_MARGIN = 0.01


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


def control_step(state: ControllerState, perception: Perception, u: float,
                 params: ControllerParams) -> tuple[ControllerState, WheelCommand, int]:
    """One control step: (new state, wheel command, LED colour).

    u is one uniform draw in [0, 1) per step; every probabilistic event (condition 1 or 2, at
    most one of which can apply in a step) compares it with its probability.
    """
    new = transition(state, perception, u, params)
    command = motor_control(motion_vector(new, perception, params), params.v_max)
    return new, command, new.colour


# --- transitions ---------------------------------------------------------------------------

def transition(state: ControllerState, perception: Perception, u: float,
               params: ControllerParams) -> ControllerState:
    """The state after this step's perception (conditions 1-9)."""
    if is_member(state.state):
        return _member_transition(state, perception, u, params)
    if is_lost(state.state):
        return _lost_transition(state, perception)
    return _explorer_transition(state, perception, u, params)


def _lost(explorer_state: State, perception: Perception) -> ControllerState:
    # Condition 5: no chain-member but another robot; condition 6: no robot (and no nest).
    lost = State.LOST_CHAIN if perception.robots() else State.LOST_ROBOTS
    return ControllerState(lost, explorer_state_before_lost=explorer_state)


def _explorer_transition(state: ControllerState, perception: Perception, u: float,
                         params: ControllerParams) -> ControllerState:
    members = perception.members()
    if not members:
        return _lost(state.state, perception)             # conditions 5, 6
    explorer = state.state
    if explorer == State.BACKWARD_EXPLORER and perception.sees(colours.NEST):
        explorer = State.FORWARD_EXPLORER                 # condition 9
    joining = state.joining
    target = None
    if joining is not None:
        target = perception.closest(joining)
        if target is None:
            joining = None                                # target out of sight: abandon
    elif len(members) == 1 and u < params.p_expl_to_chain:
        target = members[0]                               # condition 1
        joining = target.colour
    if target is not None and target.distance >= params.d_chain:
        return _become_member(target.colour, perception)
    if explorer is state.state and joining == state.joining and state.colour == colours.WHITE \
            and state.prev_colour is None \
            and state.explorer_state_before_lost is State.FORWARD_EXPLORER:
        return state            # what the line below would build (states are frozen)
    return ControllerState(explorer, joining=joining)


def _become_member(target_colour: int, perception: Perception) -> ControllerState:
    """Light up as the successor of the joined member (source 3.4.1, SPEC section 5)."""
    own = colours.successor(target_colour)
    return ControllerState(_member_sub_state(own, perception), own, prev_colour=target_colour)


def _member_sub_state(own: int, perception: Perception) -> State:
    if perception.sees(colours.successor(own)):
        return State.CHAIN_MEMBER_NOT_LAST                # condition 7
    return State.CHAIN_MEMBER_LAST                        # condition 8


def _lost_transition(state: ControllerState, perception: Perception) -> ControllerState:
    if perception.members():
        return ControllerState(state.explorer_state_before_lost)   # condition 4
    return _lost(state.explorer_state_before_lost, perception)     # conditions 5, 6


def _member_transition(state: ControllerState, perception: Perception, u: float,
                       params: ControllerParams) -> ControllerState:
    # A member that sees the prey never leaves: neither condition 2 nor condition 3 (it is
    # the end of the path the swarm is looking for; SPEC section 5, source 3.4.1).
    if not perception.sees(colours.PREY):
        if merge_releases(state, perception, params):
            return ControllerState(State.BACKWARD_EXPLORER)        # condition 3
        if only_predecessor_seen(state, perception) and u < params.p_chain_to_expl:
            return ControllerState(State.BACKWARD_EXPLORER)        # condition 2
    sub_state = _member_sub_state(state.colour, perception)               # conditions 7, 8
    if sub_state is state.state:
        return state            # unchanged (states are frozen, so it can be kept)
    return ControllerState(sub_state, state.colour, state.prev_colour, state.joining,
                           state.explorer_state_before_lost)


def merge_releases(state: ControllerState, perception: Perception,
                   params: ControllerParams) -> bool:
    """Condition 3: the closest same-colour member is nearer than d_merge (gap d - r_sbot,
    SPEC section 4) and is seen clockwise from the predecessor, i.e. the signed angle from the
    predecessor's bearing to the counterpart's, in (-pi, pi], is negative (Figure 3.11).
    Without a perceived predecessor there is no reference, so the member does not release.
    """
    counterpart = perception.closest(state.colour)
    if counterpart is None or counterpart.distance - params.r_sbot >= params.d_merge:
        return False
    predecessor = perception.closest(state.prev_colour)
    if predecessor is None:
        return False
    return normalise_angle(counterpart.bearing - predecessor.bearing) < 0.0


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


#: Uniform draws taken from a robot's generator at a time: Generator.random(n) yields the same
#: numbers as n calls of Generator.random(), in a fraction of the time.
DRAW_BATCH = 256

_NO_COLOUR = -1     # None in a packed state
#: ControllerParams fields after the strategy's index, in the order of _control.c's cparams.
_PACKED_FIELDS = ('p_expl_to_chain', 'p_chain_to_expl', 'r_sbot', 'd_camera', 'd_chain',
                  'd_expl', 'd_lost', 'd_merge', 'v_max', 'g_ad', 'g_mp', 'g_mp_moving', 'g_ac',
                  'g_al', 'g_merge')
_PACKED_PARAMS = struct.Struct(f'{1 + len(_PACKED_FIELDS)}d')
_EXPECTED_INCREMENT = float(CAMERA_ANGLE_INCREMENT)   # [rad] CameraReading.validate's default


def packed_params(params: ControllerParams) -> bytes:
    """The parameters as _control.step takes them (float64, strategy as its index)."""
    return _PACKED_PARAMS.pack(float(STRATEGIES.index(params.strategy)),
                               *(float(getattr(params, name)) for name in _PACKED_FIELDS))


def packed_state(state: ControllerState) -> tuple[int, int, int, int, int]:
    """A ControllerState as _control.step takes it: five ints, -1 for None."""
    return (int(state.state), int(state.colour),
            _NO_COLOUR if state.prev_colour is None else int(state.prev_colour),
            _NO_COLOUR if state.joining is None else int(state.joining),
            int(state.explorer_state_before_lost))


def unpacked_state(packed: tuple[int, int, int, int, int]) -> ControllerState:
    state, colour, prev_colour, joining, before_lost = packed
    return ControllerState(State(state), colour,
                           None if prev_colour == _NO_COLOUR else prev_colour,
                           None if joining == _NO_COLOUR else joining, State(before_lost))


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
        packed, left, right = taken
        if packed is not self._packed_state:
            self._state = unpacked_state(packed)
            self._packed_state = packed
        state = self._state
        return ControlOutput(WheelCommand(left, right), state.colour, state.state, None,
                             getattr(camera, 'step', 0))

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
        self.state, command, colour = control_step(self.state, perception, u, self.params)
        return ControlOutput(command, colour, self.state.state, None, step)

    def fault(self, reason: str, step: int = 0) -> ControlOutput:
        """Stop the wheels and keep the state, e.g. on stale or malformed input."""
        return ControlOutput(WheelCommand.stop(), self.state.colour, self.state.state, reason,
                             step)
