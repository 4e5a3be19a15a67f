# Copyright 2026 pm_joint_ros developers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Declares the core's ParameterSpec tables as ROS 2 parameters, and checks every change.

The specs (names, defaults, descriptions, ranges) live in ``core/parameters.py``; this module only
translates them to ``ParameterDescriptor`` entries and routes ``ros2 param set`` through the same
checks as the scenario files.
"""
from __future__ import annotations

from typing import Callable, Dict, List, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from ..core.parameters import ParameterError, ParameterSpec, Value, defaults, resolve

ROS_OWN_PARAMETERS = frozenset({'use_sim_time', 'start_type_description_service'})


def descriptor(spec: ParameterSpec) -> ParameterDescriptor:
    """The ROS descriptor of a spec: description, allowed values, range, read-only."""
    d = ParameterDescriptor(description=spec.text, read_only=not spec.dynamic,
                            additional_constraints=f'allowed: {spec.allowed}')
    if spec.low is not None and isinstance(spec.default, float):
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.low),
                                                     to_value=float(spec.high), step=0.0)]
    elif spec.low is not None and isinstance(spec.default, int):
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                        step=1)]
    return d


def declare(node: Node, specs: Sequence[ParameterSpec],
            shared: Sequence[str] = ()) -> Dict[str, Value]:
    """Declare every spec on ``node`` and return the checked values.

    Gains default to the values of the ``preset`` parameter's preset. Raises ParameterError,
    in one line naming the parameter, for a refused value or a name the node does not know
    (``shared`` names, which a ``/**`` section may give to every node, are let through).
    """
    by_name = {s.name: s for s in specs}
    values: Dict[str, Value] = {}
    if 'preset' in by_name:
        values['preset'] = by_name['preset'].check(
            _declare_one(node, by_name['preset'], by_name['preset'].default))
    base = defaults(specs, str(values.get('preset', 'default')))
    for name, spec in by_name.items():
        if name not in values:
            values[name] = _declare_one(node, spec, base[name])
    unknown = sorted(set(node._parameter_overrides) - set(by_name) - ROS_OWN_PARAMETERS
                     - set(shared))
    if unknown:
        raise ParameterError(f"{node.get_name()}: unknown parameter '{unknown[0]}': expected one "
                             f"of {', '.join(sorted(by_name))}")
    try:
        return resolve(specs, values)
    except ParameterError as err:
        raise ParameterError(f'{node.get_name()}: {err}') from None


def _declare_one(node: Node, spec: ParameterSpec, default: Value) -> Value:
    try:
        value = node.declare_parameter(spec.name, default, descriptor(spec)).value
    except InvalidParameterTypeException as err:
        given = node._parameter_overrides[spec.name].value
        raise ParameterError(f"{node.get_name()}: parameter '{spec.name}' = {given!r} has the "
                             f'wrong type: expected {spec.allowed}') from err
    except InvalidParameterValueException:
        given = node._parameter_overrides[spec.name].value
        raise ParameterError(f"{node.get_name()}: parameter '{spec.name}' = {given!r} is out "
                             f'of range: expected {spec.allowed}') from None
    return list(value) if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') else value


def on_change(node: Node, specs: Sequence[ParameterSpec], values: Dict[str, Value],
              check: Callable[[Dict[str, Value]], None],
              apply: Callable[[Dict[str, Value]], None]) -> None:
    """Route run-time changes of ``specs`` through ``spec.check`` and ``check`` (the builders).

    A refused change leaves every value as it was and returns the reason to the caller of
    ``set_parameters`` (``ros2 param set`` prints it); an accepted one is passed to ``apply``.
    """
    by_name = {s.name: s for s in specs}

    def validate(parameters: List[Parameter]) -> SetParametersResult:
        proposed = dict(values)
        try:
            for p in parameters:
                if p.name in by_name:
                    proposed[p.name] = by_name[p.name].check(_python_value(p))
            check(proposed)
        except (ParameterError, ValueError) as err:
            return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    def commit(parameters: List[Parameter]) -> None:
        changed = {p.name: _python_value(p) for p in parameters if p.name in by_name}
        if changed:
            values.update(changed)
            apply(values)

    node.add_on_set_parameters_callback(validate)
    node.add_post_set_parameters_callback(commit)


def _python_value(parameter: Parameter) -> Value:
    value = parameter.value
    return list(value) if hasattr(value, 'tolist') or isinstance(value, tuple) else value
