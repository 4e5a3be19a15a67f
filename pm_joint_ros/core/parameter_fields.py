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

"""Parameters declared once, as dataclass fields: default, unit, range, description, run-time.

A class of the core marks each field that a user may set with :func:`parameter`. Everything else
is derived from those fields: the :class:`ParameterSpec` tables of the nodes, the checks of a
scenario file and of ``ros2 param set``, the ROS parameter descriptors, the refusal messages and
``docs/parameters.md``. So adding a parameter is one edit: a field with its metadata.
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass
from typing import Any, List, Mapping, Optional, Sequence, Tuple, Type, TypeVar, Union

Value = Union[bool, int, float, str, List[float], List[str]]
T = TypeVar('T')
_KEY = 'pm_joint_ros.parameter'


class ParameterError(ValueError):
    """A parameter value that is refused, with the reason in one readable line."""


@dataclass(frozen=True)
class ParameterSpec:
    """One parameter: its default (which fixes its type), what it means and what is allowed."""

    name: str
    default: Value
    description: str
    unit: str = ''
    low: Optional[float] = None
    high: Optional[float] = None
    choices: Tuple[str, ...] = ()
    dynamic: bool = False          # may change while the node runs
    from_preset: bool = False      # the default is the chosen preset's value

    @property
    def item_type(self) -> type:
        """The type of a list parameter's items, from its default (float if empty)."""
        return type(self.default[0]) if self.default else float

    @property
    def allowed(self) -> str:
        if self.choices:
            return 'one of ' + ', '.join(self.choices)
        if self.low is not None:
            return f'{type(self.default).__name__} in [{self.low:g}, {self.high:g}]'
        if isinstance(self.default, list):
            return f'list of {self.item_type.__name__}'
        return type(self.default).__name__

    @property
    def text(self) -> str:
        """The description with its unit, as the ROS descriptor and the docs show it."""
        unit = f' [{self.unit}]' if self.unit else ''
        preset = ' (default: from the preset)' if self.from_preset else ''
        return f'{self.description}{unit}{preset}'

    def check(self, value: Any) -> Value:
        """The value if it has the right type and is allowed; otherwise ParameterError."""
        expected = type(self.default)
        wrong_type = (isinstance(value, bool) != (expected is bool)
                      or (expected is float and not isinstance(value, float))
                      or (expected is int and not isinstance(value, int))
                      or (expected is str and not isinstance(value, str))
                      or (expected is list and not (isinstance(value, (list, tuple)) and all(
                          isinstance(x, self.item_type) for x in value))))
        if wrong_type:
            hint = ' (write it with a decimal point, e.g. 8.0)' if expected is float and \
                isinstance(value, int) and not isinstance(value, bool) else ''
            raise ParameterError(f"parameter '{self.name}' = {value!r} has the wrong type: "
                                 f'expected {self.allowed}{hint}')
        self.check_allowed(value)
        return list(value) if expected is list else value

    def check_allowed(self, value: Any) -> None:
        """ParameterError unless ``value`` is one of the choices and within the range."""
        if self.choices and value not in self.choices:
            raise ParameterError(f"parameter '{self.name}' = {value!r} is not allowed: "
                                 f'expected {self.allowed}')
        if self.low is not None and not (self.low <= value <= self.high):
            raise ParameterError(f"parameter '{self.name}' = {value!r} is out of range: "
                                 f'expected {self.allowed}')


def parameter(default: Value, description: str, *, unit: str = '',
              low: Optional[float] = None, high: Optional[float] = None,
              choices: Tuple[str, ...] = (), dynamic: bool = False, from_preset: bool = False,
              name: Optional[str] = None) -> Any:
    """A dataclass field that is a user parameter.

    ``name``: its parameter name if not the field's own, for a field whose class gives the
    context (``DeadZone.lower`` is ``deadzone_lower``).
    """
    spec = dict(default=default, description=description, unit=unit, low=low, high=high,
                choices=tuple(choices), dynamic=dynamic, from_preset=from_preset, name=name)
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: list(default), metadata={_KEY: spec})
    return dataclasses.field(default=default, metadata={_KEY: spec})


@functools.lru_cache(maxsize=None)
def _parameter_fields(cls: type) -> Tuple[Tuple[dataclasses.Field, ParameterSpec], ...]:
    """The parameter fields of ``cls`` and their specs, read once per class (sweeps build many)."""
    found = []
    for f in dataclasses.fields(cls):
        if _KEY in f.metadata:
            meta = dict(f.metadata[_KEY])
            meta['name'] = meta['name'] or f.name
            found.append((f, ParameterSpec(**meta)))
    return tuple(found)


def specs_of(*classes: type) -> Tuple[ParameterSpec, ...]:
    """The parameter specs of the classes' fields, in order; a name declared twice is an error."""
    specs: List[ParameterSpec] = []
    for cls in classes:
        specs += [spec for _, spec in _parameter_fields(cls)]
    names = [s.name for s in specs]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise TypeError(f'parameter {twice[0]!r} is declared twice')
    return tuple(specs)


def build(cls: Type[T], values: Mapping[str, Value], **others: Any) -> T:
    """An instance of ``cls`` from parameter values by name (``others``: its other fields)."""
    kwargs = {f.name: tuple(values[s.name]) if isinstance(s.default, list) else values[s.name]
              for f, s in _parameter_fields(cls)}
    return cls(**kwargs, **others)


def check_fields(instance: object) -> None:
    """ParameterError unless every parameter field of ``instance`` is allowed and finite.

    Called from ``__post_init__``, so that an object built in code obeys the same ranges as one
    built from a scenario file or a ROS parameter.
    """
    for f, spec in _parameter_fields(type(instance)):
        value = getattr(instance, f.name)
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(f"parameter '{spec.name}' = {value!r} must be finite")
        spec.check_allowed(value)


def parameters_markdown(nodes: Mapping[str, Sequence[type]]) -> str:
    """docs/parameters.md: every parameter of ``nodes`` (name -> its parameter classes)."""
    lines = ['# Parameters', '',
             'Generated from the dataclass fields that declare them; regenerate with',
             '`python -m pm_joint_ros.ros.parameter_list > docs/parameters.md`.',
             '"run time": may change with `ros2 param set` while the node runs.',
             'A scenario file gives them under `plant:` or `controller:` (or `/**` for every',
             "node). Gains default to the chosen `preset`'s values (the `default` preset shown)."]
    for node, classes in nodes.items():
        lines += ['', f'## {node}', '', '| name | default | unit | allowed | run time | what |',
                  '|---|---|---|---|---|---|']
        for spec in specs_of(*classes):
            what = spec.description.replace('|', '\\|')      # a table cell
            lines.append(f'| `{spec.name}` | `{spec.default!r}` | {spec.unit} | {spec.allowed} '
                         f"| {'yes' if spec.dynamic else 'no'} | {what} |")
    return '\n'.join(lines) + '\n'
