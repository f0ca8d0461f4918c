"""Declaring parameters with descriptors, as ros2/demos does.

A ParamSpec (emobot_common.param_spec, pure, so cores and tools share the
tables) names a parameter, its default, a description and (for numbers) a
range; rclpy itself refuses values outside a FloatingPointRange/IntegerRange, and
`choices` adds a check for string parameters through an on-set callback.
"""
from typing import Sequence

from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.parameter import Parameter

from emobot_common.param_spec import ParamSpec

__all__ = ['ParamSpec', 'declare_parameters']


def _descriptor(spec: ParamSpec) -> ParameterDescriptor:
    text = spec.description
    if spec.choices:
        text += ' (one of: ' + ', '.join(spec.choices) + ')'
    descriptor = ParameterDescriptor(description=text, read_only=spec.read_only)
    if spec.min is not None or spec.max is not None:
        lo = spec.min if spec.min is not None else -1e300
        hi = spec.max if spec.max is not None else 1e300
        if isinstance(spec.default, bool):
            pass
        elif isinstance(spec.default, int):
            descriptor.integer_range = [
                IntegerRange(from_value=int(lo), to_value=int(min(hi, 2**62)), step=0)]
        else:
            descriptor.floating_point_range = [
                FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)]
    return descriptor


def _accept_whole_numbers_for_doubles(overrides: dict, spec: ParamSpec) -> None:
    """`-p speed:=2` gives an INTEGER override; rclpy would refuse it for a double parameter.

    rclpy reads command-line overrides from Node._parameter_overrides at declare
    time; a whole number given for a double is turned into that double first.
    """
    given = overrides.get(spec.name)
    if (given is not None and isinstance(spec.default, float)
            and given.type_ == Parameter.Type.INTEGER):
        overrides[spec.name] = Parameter(spec.name, Parameter.Type.DOUBLE, float(given.value))


def declare_parameters(node, specs: Sequence[ParamSpec]) -> dict:
    """Declare every spec on the node; return {name: value} as read at start-up.

    A start-up value outside its range or choices raises ValueError naming the
    parameter, so the node stops with a clear message instead of running wrong.
    """
    values = {}
    by_name = {spec.name: spec for spec in specs}
    overrides = getattr(node, '_parameter_overrides', {})
    for spec in specs:
        _accept_whole_numbers_for_doubles(overrides, spec)
        try:
            param = node.declare_parameter(spec.name, spec.default, _descriptor(spec))
        except Exception as exc:  # rclpy raises several types for a bad override
            raise ValueError(f'parameter {spec.name!r}: {exc}') from None
        values[spec.name] = param.value
        if spec.choices and param.value not in spec.choices:
            raise ValueError(
                f'parameter {spec.name!r} = {param.value!r}: must be one of {list(spec.choices)}')

    def check_choices(params):
        for param in params:
            spec = by_name.get(param.name)
            if spec and spec.choices and param.value not in spec.choices:
                return SetParametersResult(
                    successful=False, reason=f'{param.name} must be one of {list(spec.choices)}')
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(check_choices)
    return values
