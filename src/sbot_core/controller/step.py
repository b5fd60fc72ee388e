"""One control step of the chain-formation controller (source 3.4), as a pure function.

`control_step` is a function of (state, perception, one uniform draw, parameters) alone, so the
ROS node, the headless runner and any batch engine compute identical steps: first the
transitions from the previous state and the current perception (transitions.py), then the
behaviours of the new state (motion.py), then the motor function (3.4.3.4, motor.py).
"""

from typing import NamedTuple

from sbot_core.controller.motion import motion_vector
from sbot_core.controller.motor import motor_control
from sbot_core.controller.params import ControllerParams
from sbot_core.controller.perception import Perception
from sbot_core.controller.readings import WheelCommand
from sbot_core.controller.states import Condition
from sbot_core.controller.transitions import ControllerState, transition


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
