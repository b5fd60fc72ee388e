"""ROS parameter declarations of the controller node, one per field of ControllerParams.

Every value of the source's Table 3.3 is a parameter under its own name, in SI units, with the
description and range of its field (sbot_core.fields); the probabilities are enforced to
[0, 1] by their descriptors.
"""

from dataclasses import fields

from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, ParameterType
from rcl_interfaces.msg import IntegerRange
from rclpy.node import Node
from sbot_core.controller.params import ControllerParams
from sbot_core.fields import field_type, ros_descriptor, settings


def declare_controller_parameters(node: Node) -> None:
    """Declare every ControllerParams field plus `seed` and `sensor_timeout`."""
    defaults = ControllerParams()
    for f, meta in settings(ControllerParams):
        node.declare_parameter(f.name, getattr(defaults, f.name),
                               ros_descriptor(f.name, field_type(f), meta))
    node.declare_parameter('seed', 0, ParameterDescriptor(
        name='seed', type=ParameterType.PARAMETER_INTEGER, read_only=True,
        description="seed of this robot's own random generator (probabilistic events)",
        integer_range=[IntegerRange(from_value=0, to_value=2**63 - 1, step=1)]))
    node.declare_parameter('sensor_timeout', 1.0, ParameterDescriptor(
        name='sensor_timeout', type=ParameterType.PARAMETER_DOUBLE,
        description='stop the wheels when no camera scan arrived for this long [s] '
                    '(node clock: sim time under use_sim_time)',
        floating_point_range=[FloatingPointRange(from_value=0.01, to_value=3600.0, step=0.0)]))


def read_controller_params(node: Node, overrides: dict | None = None) -> ControllerParams:
    """Build ControllerParams from the node's parameters; ValueError names a bad value."""
    values = {f.name: node.get_parameter(f.name).value for f in fields(ControllerParams)}
    values.update(overrides or {})
    for name, value in values.items():
        if name != 'strategy' and isinstance(value, int):
            values[name] = float(value)
    return ControllerParams(**values)
