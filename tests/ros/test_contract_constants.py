"""The core's codes are the messages' constants: colours.* = LedColour.*, State.* and
Condition.* = ControllerStatus.*, so raw bytes convert either way without a table."""

from helpers.ros_required import import_rclpy
import_rclpy()

from sbot_core import colours  # noqa: E402
from sbot_core.controller.states import Condition, State  # noqa: E402
from swarm_interfaces.msg import ControllerStatus, LedColour  # noqa: E402


def test_colour_codes_are_the_led_colour_constants():
    for code, name in colours.NAMES.items():
        assert getattr(LedColour, name.upper()) == code
    led = {n for n in dir(LedColour) if n.isupper() and isinstance(getattr(LedColour, n), int)}
    assert led == {name.upper() for name in colours.NAMES.values()}


def test_states_and_conditions_are_the_controller_status_constants():
    for state in State:
        assert getattr(ControllerStatus, state.name) == state
    for condition in Condition:
        assert getattr(ControllerStatus, f'CONDITION_{condition.name}') == condition
    names = {n for n in dir(ControllerStatus) if n.isupper()
             and isinstance(getattr(ControllerStatus, n), int)}
    assert names == {s.name for s in State} | {f'CONDITION_{c.name}' for c in Condition}
