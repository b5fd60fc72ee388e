"""What a settings field is, said once: its help text, unit, bounds and names elsewhere.

The trial specification (experiments.trial_spec.TrialSpec) and the controller parameters
(controller.params.ControllerParams) declare their fields with `setting(...)`. From that one
table come the checks and their error messages, the `experiment trial` options, the ROS
parameter declarations of the sim and controller nodes (with their ranges) and the arguments
of the launch files, so a bound or a name cannot differ between them.
"""

from dataclasses import dataclass, Field, field, fields
import math
from typing import Any


class FieldError(ValueError):
    """A settings value that cannot be used; the message names the field and the bounds."""


@dataclass(frozen=True)
class FieldInfo:
    """A field's description; bounds are inclusive unless marked open."""

    help: str
    unit: str = ''                    # '[m]', '[s]', '[1/step]', ... ('' for none)
    low: float | None = None
    high: float | None = None
    low_open: bool = False            # low itself is not allowed
    high_open: bool = False
    choices: tuple | None = None      # allowed values of a string field
    #: The sim node's ROS parameter for this field; None when the sim does not take it.
    sim_parameter: str | None = None
    #: The `experiment trial` option ('--' + this); None: no option. Flags of bool fields set
    #: the field to `flag_value`.
    option: str | None = None
    flag_value: bool = True

    def bounds_text(self) -> str:
        if self.choices:
            return 'one of ' + ', '.join(map(str, self.choices))
        lo = '-inf' if self.low is None else _number(self.low)
        hi = 'inf' if self.high is None else _number(self.high)
        return f'{"(" if self.low_open else "["}{lo}, {hi}{")" if self.high_open else "]"}'


def _number(value: float) -> str:
    return f'{value:g}' if isinstance(value, float) else str(value)


def setting(default: Any, help: str, unit: str = '', *, low: float | None = None,
            high: float | None = None, low_open: bool = False, high_open: bool = False,
            choices: tuple | None = None, sim: str | None = None, option: str | None = None,
            flag_value: bool = True) -> Any:
    """A dataclass field carrying its FieldInfo."""
    info = FieldInfo(help, unit, low, high, low_open, high_open, choices, sim, option,
                     flag_value)
    return field(default=default, metadata={'info': info})


def info(f: Field) -> FieldInfo:
    found = f.metadata.get('info')
    if found is None:
        raise TypeError(f'field {f.name} has no FieldInfo (declare it with setting())')
    return found


def settings(cls) -> list[tuple[Field, FieldInfo]]:
    """(field, info) of every field of a settings dataclass, in declaration order."""
    return [(f, info(f)) for f in fields(cls)]


def field_type(f: Field) -> type:
    """The field's Python type (bool, int, float or str) from its annotation."""
    if isinstance(f.type, type):
        return f.type
    return {'bool': bool, 'int': int, 'float': float, 'str': str}[str(f.type)]


def check(name: str, kind: type, value: Any, meta: FieldInfo) -> Any:
    """`value` if it is a valid `kind` within the bounds (an int is taken for a float); else
    FieldError naming the field, its unit and its bounds."""
    where = f'{name}{" " + meta.unit if meta.unit else ""}'
    if kind is bool:
        if not isinstance(value, bool):
            raise FieldError(f'{name} must be true or false, not {value!r}')
        return value
    if kind is str:
        if not isinstance(value, str) or (meta.choices and value not in meta.choices):
            raise FieldError(f'{name} must be {meta.bounds_text()}, not {value!r}')
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            (kind is int and not isinstance(value, int)):
        raise FieldError(f'{name} must be {"an integer" if kind is int else "a number"} in '
                         f'{meta.bounds_text()}{" " + meta.unit if meta.unit else ""}, '
                         f'not {value!r}')
    if kind is float:
        if not math.isfinite(value):
            raise FieldError(f'{where} must be finite, in {meta.bounds_text()}, not {value!r}')
        value = float(value)
    too_low = meta.low is not None and (value < meta.low or (meta.low_open and value == meta.low))
    too_high = meta.high is not None and \
        (value > meta.high or (meta.high_open and value == meta.high))
    if too_low or too_high:
        raise FieldError(f'{where} must be in {meta.bounds_text()}, not {value!r}')
    return value


def check_all(obj) -> None:
    """check() every field of a settings dataclass instance."""
    for f, meta in settings(type(obj)):
        check(f.name, field_type(f), getattr(obj, f.name), meta)


#: ROS floating-point ranges are closed: an open bound is moved in by this much.
OPEN_BOUND_MARGIN = 1e-9
#: ROS integer parameters are int64.
INT64_MAX = 2 ** 63 - 1


@dataclass(frozen=True)
class ParameterSpec:
    """What a ROS ParameterDescriptor says of a field (built by the nodes, which have rclpy)."""

    description: str
    kind: type                        # bool, int, float or str
    float_range: tuple[float, float] | None = None
    int_range: tuple[int, int] | None = None
    additional_constraints: str = ''


def parameter_spec(kind: type, meta: FieldInfo) -> ParameterSpec:
    """The ROS parameter description and range of a field."""
    description = f'{meta.help}{" " + meta.unit if meta.unit else ""}'
    if kind is float and (meta.low is not None or meta.high is not None):
        margin_low = OPEN_BOUND_MARGIN if meta.low_open else 0.0
        margin_high = OPEN_BOUND_MARGIN if meta.high_open else 0.0
        lo = -math.inf if meta.low is None else meta.low + margin_low
        hi = math.inf if meta.high is None else meta.high - margin_high
        return ParameterSpec(description, kind, float_range=(float(lo), float(hi)))
    if kind is int:
        lo = -INT64_MAX if meta.low is None else int(meta.low) + int(meta.low_open)
        hi = INT64_MAX if meta.high is None else int(meta.high) - int(meta.high_open)
        return ParameterSpec(description, kind, int_range=(lo, hi))
    if kind is str and meta.choices:
        return ParameterSpec(description, kind,
                             additional_constraints='one of: ' + ', '.join(meta.choices))
    return ParameterSpec(description, kind)


def ros_descriptor(name: str, kind: type, meta: FieldInfo, read_only: bool = False):
    """The field's rcl_interfaces ParameterDescriptor, for the nodes' declarations.

    The one place the core touches a ROS type: it imports rcl_interfaces when called (in a
    node), so the core itself imports and tests without ROS.
    """
    from rcl_interfaces.msg import (
        FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType)
    spec = parameter_spec(kind, meta)
    types = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
             float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING}
    d = ParameterDescriptor(name=name, type=types[kind], description=spec.description,
                            additional_constraints=spec.additional_constraints,
                            read_only=read_only)
    if spec.float_range is not None:
        d.floating_point_range = [FloatingPointRange(
            from_value=spec.float_range[0], to_value=spec.float_range[1], step=0.0)]
    if spec.int_range is not None:
        d.integer_range = [IntegerRange(from_value=spec.int_range[0],
                                        to_value=spec.int_range[1], step=1)]
    return d
