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

"""An uncertainty set around a scenario: what a sweep runs, read from YAML and sampled per run.

    scenario: case1_deadzone          # a name in config/ or a file
    controller: adaptive_inverse:inverse   # file or LAW:PRESET, as the study names them
    count: 1000                       # draws (times the grid's points)
    seed: 1
    duration: 20.0                    # simulated s per run
    bars: {rms_e1_ss: 2.0e-4}         # a run passes a bar if its metric is <= the bound
    parameters:                       # any plant or controller parameter (docs/parameters.md)
      deadzone_lower: {uniform: [-5.0, -1.0]}
      alpha: {log_uniform: [0.05, 0.2]}
      initialization: {choice: [constant, random]}
      rate_breakpoint: {grid: [500.0, 1000.0]}
      inertia: {scale_uniform: [0.7, 1.3]}   # the scenario's value times a uniform factor

Runs are numbered ``0 .. count * G - 1`` (G: the grid's points, their cartesian product in the
order declared): run ``i`` is grid point ``i % G`` with draw ``i // G``, and the draw's random
values come from ``numpy.random.default_rng([seed, draw])`` alone, in the order declared. So a
run's values do not depend on which process runs it or on the chunking, and every grid point
sees the same draws (a paired comparison). docs/sweeps.md.
"""
from __future__ import annotations

import dataclasses
import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from .metrics import COMPENSATION_KEYS, METRIC_KEYS
from .parameter_fields import ParameterError, ParameterSpec, Value
from .parameters import NODE_PARAMETERS, build_controller, build_plant
from .scenarios import Scenario, check_entries, load_scenario, read_yaml, scenario_path
from .study_runs import CONTROLLERS

RANDOM_KINDS = ('uniform', 'log_uniform', 'choice', 'scale_uniform')
KINDS = RANDOM_KINDS + ('grid',)
RANGE_KINDS = ('uniform', 'log_uniform', 'scale_uniform')
KEYS = ('scenario', 'controller', 'count', 'seed', 'duration', 'bars', 'parameters')
# the metrics a bar may bound: every numeric metric of the study's row
BAR_METRICS = tuple(k for k in METRIC_KEYS + COMPENSATION_KEYS
                    if k not in ('diverged', 'diverged_at'))


@dataclass(frozen=True)
class Distribution:
    """One swept parameter: its name, the kind of distribution and its values or range."""

    name: str
    kind: str                     # one of KINDS
    values: Tuple[Value, ...]     # [low, high] of a range kind; the list of choice and grid


@dataclass(frozen=True)
class UncertaintySet:
    """A checked sweep file: the scenario, the controller, the distributions, count and seed."""

    path: Path
    scenario: Scenario
    controller: str
    count: int
    seed: int
    duration: float
    bars: Dict[str, float]
    parameters: Tuple[Distribution, ...]
    fixed: Mapping[str, Value] = dataclasses.field(default_factory=dict)  # over every run

    def with_fixed(self, values: Mapping[str, Value]) -> 'UncertaintySet':
        """The same set and draws with ``values`` (a tune's candidate gains) in every run."""
        return dataclasses.replace(self, fixed={**self.fixed, **values})

    def with_seed(self, seed: int) -> 'UncertaintySet':
        """The same set drawn from another seed (fresh draws, as for a certification)."""
        return dataclasses.replace(self, seed=seed)

    @property
    def grid(self) -> List[Tuple[Value, ...]]:
        """The grid's points (one empty point without grid parameters)."""
        return list(itertools.product(*(d.values for d in self.parameters if d.kind == 'grid')))

    @property
    def runs(self) -> int:
        return self.count * len(self.grid)

    @property
    def names(self) -> Tuple[str, ...]:
        return tuple(d.name for d in self.parameters)

    def draw_of(self, run: int) -> int:
        """The draw of a run: the index of its random values' generator."""
        return run // len(self.grid)

    def values(self, run: int) -> Dict[str, Value]:
        """The sampled parameter values of run ``run``, in the order declared."""
        if not 0 <= run < self.runs:
            raise ParameterError(f'{self.path}: run {run} does not exist: expected 0 to '
                                 f'{self.runs - 1}')
        grid = self.grid
        point = iter(grid[run % len(grid)])
        rng = np.random.default_rng([self.seed, self.draw_of(run)])
        sampled: Dict[str, Value] = {}
        for d in self.parameters:
            if d.kind == 'grid':
                sampled[d.name] = next(point)
            elif d.kind == 'uniform':
                sampled[d.name] = float(rng.uniform(d.values[0], d.values[1]))
            elif d.kind == 'log_uniform':
                sampled[d.name] = float(np.exp(rng.uniform(math.log(d.values[0]),
                                                           math.log(d.values[1]))))
            elif d.kind == 'scale_uniform':
                sampled[d.name] = _base_value(self.scenario, d.name) * float(
                    rng.uniform(d.values[0], d.values[1]))
            else:
                sampled[d.name] = d.values[int(rng.integers(len(d.values)))]
        return sampled

    def scenario_of(self, run: int) -> Tuple[Scenario, Dict[str, Value]]:
        """Run ``run``'s scenario (the sampled values in its sections) and controller overrides.

        The overrides are the sampled and the fixed controller values, which go over a preset's
        gains too.
        """
        sampled = {**self.values(run), **self.fixed}
        plant_names = {s.name for s in NODE_PARAMETERS['plant']}
        controller_names = {s.name for s in NODE_PARAMETERS['controller']}
        overrides = {k: v for k, v in sampled.items() if k in controller_names}
        scenario = dataclasses.replace(
            self.scenario, name=f'{self.scenario.name}_run{run}',
            plant={**self.scenario.plant, **{k: v for k, v in sampled.items()
                                             if k in plant_names}},
            controller={**self.scenario.controller, **overrides})
        return scenario, overrides

    def check_runs(self) -> None:
        """ParameterError naming the first run whose sampled plant or controller is refused.

        Each value is within its range by construction; this catches combinations (a dead-zone
        whose bounds cross, a law's limits) before any run starts.
        """
        for run in range(self.runs):
            scenario, _ = self.scenario_of(run)
            try:
                build_plant(scenario.plant)
                build_controller(scenario.controller)
            except ValueError as err:
                raise ParameterError(f'{self.path}: run {run} '
                                     f'({_describe(self.values(run))}): {err}') from None


def _describe(values: Mapping[str, Value]) -> str:
    return ', '.join(f'{k} = {v!r}' for k, v in values.items())


def _spec(name: str) -> Optional[ParameterSpec]:
    for specs in NODE_PARAMETERS.values():
        for spec in specs:
            if spec.name == name:
                return spec
    return None


def _base_value(scenario: Scenario, name: str) -> float:
    section = scenario.plant if name in scenario.plant else scenario.controller
    return float(section[name])


def _number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


def distribution(name: str, given: Any, scenario: Scenario) -> Distribution:
    """The checked distribution ``{KIND: values}`` of parameter ``name``; ParameterError."""
    spec = _spec(name)
    if spec is None:
        known = sorted({s.name for specs in NODE_PARAMETERS.values() for s in specs})
        raise ParameterError(f"unknown parameter '{name}': expected one of {', '.join(known)}")
    if not (isinstance(given, dict) and len(given) == 1 and next(iter(given)) in KINDS):
        raise ParameterError(f"'{name}' = {given!r}: expected one mapping "
                             f"{{KIND: [...]}} with KIND one of {', '.join(KINDS)}")
    kind, values = next(iter(given.items()))
    if not isinstance(values, list) or not values:
        raise ParameterError(f"'{name}': {kind} = {values!r}: expected a non-empty list")
    if kind in ('choice', 'grid'):
        return Distribution(name, kind, tuple(spec.check(v) for v in values))
    if not isinstance(spec.default, float):
        raise ParameterError(f"'{name}': {kind} needs a float parameter, '{name}' is "
                             f'{spec.allowed}: use choice or grid')
    if len(values) != 2 or not all(_number(v) for v in values):
        raise ParameterError(f"'{name}': {kind} = {values!r}: expected [low, high], two "
                             'finite numbers')
    low, high = (float(v) for v in values)
    if not low < high:
        raise ParameterError(f"'{name}': {kind} = {values!r} is an empty or inverted range: "
                             'expected low < high')
    if kind == 'log_uniform' and not low > 0.0:
        raise ParameterError(f"'{name}': log_uniform = {values!r}: expected 0 < low < high")
    ends = (low, high) if kind != 'scale_uniform' else \
        (_base_value(scenario, name) * low, _base_value(scenario, name) * high)
    for end in ends:
        spec.check(end)
    return Distribution(name, kind, (low, high))


def check_bars(given: Any) -> Dict[str, float]:
    """The bars ``{metric: bound}`` of ``given``, checked: metrics of BAR_METRICS, numbers."""
    if not isinstance(given, dict):
        raise ParameterError(f'bars = {given!r}: expected a mapping metric: bound')
    bars = {}
    for metric, bound in given.items():
        if metric not in BAR_METRICS:
            raise ParameterError(f"bars: unknown metric '{metric}': expected one of "
                                 + ', '.join(BAR_METRICS))
        if not _number(bound):
            raise ParameterError(f"bars: '{metric}' = {bound!r}: expected a finite number")
        bars[metric] = float(bound)
    return bars


def _field(document: Dict[str, Any], key: str, kind: type, default: Any) -> Any:
    value = document.get(key, default)
    if kind is float and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    if not isinstance(value, kind) or isinstance(value, bool):
        raise ParameterError(f"'{key}' = {value!r} has the wrong type: expected "
                             f'{kind.__name__}')
    return value


def load_uncertainty_set(path: Union[str, Path]) -> UncertaintySet:
    """Read and check a sweep file; every error is ParameterError naming the file and entry."""
    path = Path(path)
    document = read_yaml(path, 'sweep file')
    try:
        check_entries(document, KEYS)
        if 'scenario' not in document:
            raise ParameterError("no 'scenario' entry: expected a scenario name or file")
        scenario = load_scenario(scenario_path(_field(document, 'scenario', str, '')))
        controller = _field(document, 'controller', str, 'file')
        if controller not in CONTROLLERS:
            raise ParameterError(f"controller '{controller}': expected one of "
                                 + ', '.join(CONTROLLERS))
        count = _field(document, 'count', int, 1)
        if count < 1:
            raise ParameterError(f"'count' = {count}: expected at least 1 run")
        seed = _field(document, 'seed', int, 0)
        if seed < 0:
            raise ParameterError(f"'seed' = {seed}: expected an int >= 0")
        duration = _field(document, 'duration', float, 20.0)
        if not (math.isfinite(duration) and duration > 0.0):
            raise ParameterError(f"'duration' = {duration}: expected simulated seconds > 0")
        bars = check_bars(document.get('bars', {}))
        given = _field(document, 'parameters', dict, {})
        parameters = []
        for name, declared in given.items():
            try:
                parameters.append(distribution(str(name), declared, scenario))
            except ParameterError as err:
                message = str(err)
                raise ParameterError(message if f"'{name}'" in message
                                     else f"'{name}': {message}") from None
    except ParameterError as err:
        message = str(err)
        raise ParameterError(message if message.startswith(str(path))
                             else f'{path}: {message}') from None
    return UncertaintySet(path, scenario, controller, count, seed, duration, bars,
                          tuple(parameters))
