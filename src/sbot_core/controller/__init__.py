"""The s-bot chain-formation controller (source Chapter 3): parameters, states and conditions,
perception, behaviours, the choice of chain-member, the motor function and the control step.

The Python modules are the definition; `Controller.step` runs the same step compiled
(_control.c), and falls back to the Python for what the compiled step declines.
"""

from sbot_core.controller.controller import Controller, ControlOutput
from sbot_core.controller.params import ControllerParams, STRATEGIES
from sbot_core.controller.readings import CameraReading, ProximityReading, WheelCommand
from sbot_core.controller.states import Condition, State
from sbot_core.controller.step import control_step, StepResult
from sbot_core.controller.transitions import ControllerState

__all__ = ['CameraReading', 'Condition', 'control_step', 'ControlOutput', 'Controller',
           'ControllerParams', 'ControllerState', 'ProximityReading', 'State', 'STRATEGIES',
           'StepResult', 'WheelCommand']
