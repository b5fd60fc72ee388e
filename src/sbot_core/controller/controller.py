"""One robot's controller: its state, its random generator, input checking, and the compiled
control step (_control.c) with its definition in Python (step.control_step) as the fall-back.

The controller never raises on bad input: a malformed reading stops the wheels and is reported.
"""

import struct
from typing import NamedTuple

import numpy as np

import sbot_core.controller._control as _control
from sbot_core.controller.params import ControllerParams, STRATEGIES
from sbot_core.controller.perception import Perception
from sbot_core.controller.readings import CAMERA_ANGLE_INCREMENT, CameraReading, \
    ProximityReading, WheelCommand
from sbot_core.controller.states import Condition, State
from sbot_core.controller.step import control_step
from sbot_core.controller.transitions import ControllerState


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


def _check_compiled_step() -> None:
    """The compiled step's constants are this Python's (a stale build would compute another
    controller): raise ImportError naming the first that differs."""
    from sbot_core import colours
    from sbot_core.controller import transitions
    from sbot_core.controller.perception import SIGHTING_WIDTH
    expected = {'PARAMETERS': ('strategy',) + _PACKED_FIELDS + _PACKED_DERIVED,
                'JOIN_MARGIN': transitions.JOIN_MARGIN, 'FOLD_ANGLE': transitions.FOLD_ANGLE,
                'SIGHTING_WIDTH': SIGHTING_WIDTH, 'NO_COLOUR': _NO_COLOUR,
                'STATE_FIELDS': len(packed_state(ControllerState()))}
    expected.update({s.name: int(s) for s in State})
    expected.update({f'COND_{c.name}': int(c) for c in Condition})
    expected.update({name.upper(): code for code, name in colours.NAMES.items()})
    for name, value in expected.items():
        if getattr(_control, name, None) != value:
            raise ImportError(f'sbot_core.controller._control is stale: its {name} is '
                              f'{getattr(_control, name, None)!r}, the Python\'s {value!r}; '
                              'rebuild it (make setup)')


_check_compiled_step()


class Controller:
    """One robot's controller: its state, its random generator, and input checking.

    Exactly one uniform draw is used per step with valid input; a step with invalid input
    uses none, so a rejected message does not shift the robot's random sequence. The draws
    are taken from `rng` DRAW_BATCH at a time (the same sequence).

    `step` runs the compiled control step (_control.c); `step_reference` is its definition in
    Python, which `step` falls back to for whatever the compiled step declines (malformed
    input, whose error only the Python names; other array types). The tests hold the two
    bit-identical, and count the fall-backs.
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
