"""ROS parameter declarations of the controller node, one per field of ControllerParams.

Every value of the source's Table 3.3 is a parameter under its own name, in SI units, with a
description and, where it has one, a range; the probabilities are enforced to [0, 1] by their
descriptors (SPEC section 3).
"""

from dataclasses import fields

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rclpy.node import Node
from sbot_core.controller.params import (
    ControllerParams, GAIN_FIELDS, PROBABILITY_FIELDS, STRATEGIES)

DESCRIPTIONS = {
    'strategy': 'chain-member strategy (source 3.4.3.2): static | aligning | moving',
    'p_expl_to_chain': 'probability per control step that an explorer aggregates (condition 1)',
    'p_chain_to_expl': 'probability per control step that a last member leaves (condition 2)',
    'r_sbot': 's-bot radius [m]',
    'd_camera': 'camera sensing range [m]',
    'd_chain': 'desired distance between two neighbouring chain-members [m]',
    'd_expl': 'desired distance between an explorer and its chosen chain-member [m]',
    'd_lost': 'desired distance of a lost robot to other detected robots [m]',
    'd_merge': 'gap below which two chain-members of the same colour merge [m]',
    'v_max': 'maximum wheel ground speed [m/s]',
    't_control': 'control time step [s]',
    'g_ad': 'gain of adjust distance',
    'g_mp': 'gain of move perpendicular for explorers (eq. 3.4)',
    'g_mp_moving': 'gain of move perpendicular of the last member, moving strategy (eq. 3.10)',
    'g_ac': 'gain of avoid collisions',
    'g_al': 'gain of align (adjust angle, eq. 3.6)',
    'g_merge': 'gain of the merge behaviour (eq. 3.7)',
    't_orphan': 'a member that has not perceived its predecessor for this long leaves the '
                'chain [s] (not in the source; README, deviations)',
}

#: Upper ends of the ranges of the positive distances, times and gains: generous, but they catch
#: a value given in centimetres where metres are meant.
UPPER = {'r_sbot': 1.0, 'd_camera': 10.0, 'd_chain': 10.0, 'd_expl': 10.0, 'd_lost': 10.0,
         'd_merge': 1.0, 'v_max': 2.0, 't_control': 10.0, 't_orphan': 3600.0}
GAIN_UPPER = 100.0
#: ROS floating-point ranges are closed; this stands in for "> 0".
TINY = 1e-9


def _descriptor(name: str) -> ParameterDescriptor:
    d = ParameterDescriptor(name=name, description=DESCRIPTIONS.get(name, name))
    if name == 'strategy':
        d.type = ParameterType.PARAMETER_STRING
        d.additional_constraints = 'one of: ' + ', '.join(STRATEGIES)
    elif name in PROBABILITY_FIELDS:
        d.type = ParameterType.PARAMETER_DOUBLE
        d.floating_point_range = [FloatingPointRange(from_value=0.0, to_value=1.0, step=0.0)]
    elif name in GAIN_FIELDS:
        d.type = ParameterType.PARAMETER_DOUBLE
        d.floating_point_range = [
            FloatingPointRange(from_value=0.0, to_value=GAIN_UPPER, step=0.0)]
    else:
        d.type = ParameterType.PARAMETER_DOUBLE
        d.floating_point_range = [
            FloatingPointRange(from_value=TINY, to_value=UPPER[name], step=0.0)]
    return d


def declare_controller_parameters(node: Node) -> None:
    """Declare every ControllerParams field plus `seed` and `sensor_timeout`."""
    defaults = ControllerParams()
    for f in fields(ControllerParams):
        node.declare_parameter(f.name, getattr(defaults, f.name), _descriptor(f.name))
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
