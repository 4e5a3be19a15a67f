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

"""The study's controllers, one run of a scenario with one of them, and its row of metrics.

Shared by the commands that run scenarios offline (``study``, ``sweep``), so that a sweep's run is
the study's run: the same controller built the same way, the same simulation, the same row.
"""
from __future__ import annotations

import dataclasses
import functools
from types import MappingProxyType
from typing import Dict, Mapping, Optional, Tuple

from .control_law import PRESETS, Law
from .metrics import COMPENSATION_KEYS, METRIC_KEYS, compensation_metrics
from .parameter_fields import Value
from .parameters import (ParameterError, build_controller, build_estimating_controller,
                         build_oracle, build_plant, build_reference)
from .scenarios import Scenario
from .simulation import SimulationResult, simulate

FILE = 'file'      # the study's name for the scenario file's own controller
ORACLE = 'oracle_inverse'
# LAW:PRESET -> (law, preset); oracle_inverse wraps its law with the true dead-zone's inverse
PRESET_CONTROLLERS: Dict[str, Tuple[Law, str]] = {
    'adaptive_nn:default': (Law.ADAPTIVE_NN, 'default'),
    'adaptive_nn:paper': (Law.ADAPTIVE_NN, 'paper'),
    'pd:default': (Law.PD, 'default'),
    'nn_no_compensator:default': (Law.NN_NO_COMPENSATOR, 'default'),
    f'{ORACLE}:default': (Law.NN_NO_COMPENSATOR, 'default'),
    'adaptive_inverse:inverse': (Law.ADAPTIVE_INVERSE, 'inverse'),
    'adaptive_inverse:inverse_valve': (Law.ADAPTIVE_INVERSE, 'inverse_valve'),
    'adaptive_inverse:inverse_observer': (Law.ADAPTIVE_INVERSE, 'inverse_observer'),
}
CONTROLLERS = (FILE,) + tuple(PRESET_CONTROLLERS)
DEADZONE_KEYS = ('deadzone_lower', 'deadzone_upper', 'slope_lower', 'slope_upper')
ROW_KEYS = ('scenario', 'controller', 'gains', 'control_rate', 'duration') + DEADZONE_KEYS \
    + METRIC_KEYS + COMPENSATION_KEYS


@functools.lru_cache(maxsize=None)
def preset_values(preset: str) -> Mapping[str, Value]:
    """The gains of a preset by parameter name (read once: a sweep builds a controller a run)."""
    return MappingProxyType(dataclasses.asdict(PRESETS[preset]))


def controller_values(scenario: Scenario, name: str,
                      overrides: Optional[Mapping[str, Value]] = None) -> Dict[str, Value]:
    """The controller parameter values of the study's controller ``name`` (CONTROLLERS).

    ``file`` is the scenario's own controller. ``LAW:PRESET`` is LAW with PRESET's gains over the
    scenario's other controller values (so the valve's command_limit and the velocity_source
    hold for every row). ``overrides`` (a sweep's sampled controller values) go over everything,
    the preset's gains too.
    """
    overrides = dict(overrides or {})
    if name == FILE:
        return {**scenario.controller, **overrides}
    if name not in PRESET_CONTROLLERS:
        raise ParameterError(f"controller {name!r} must be one of {', '.join(CONTROLLERS)}")
    law, preset = PRESET_CONTROLLERS[name]
    return {**scenario.controller, **preset_values(preset), 'law': law.value,
            'preset': preset, **overrides}


def controller_for(scenario: Scenario, name: str,
                   overrides: Optional[Mapping[str, Value]] = None):
    """The study's controller ``name`` built from ``controller_values``.

    ``oracle_inverse:default`` is ``nn_no_compensator`` followed by the exact inverse of the
    scenario's true dead-zone.
    """
    values = controller_values(scenario, name, overrides)
    if name == FILE:
        return build_estimating_controller(values, build_controller(values))
    law = build_oracle(values, build_plant(scenario.plant).actuator.deadzone) \
        if name.startswith(ORACLE) else build_controller(values)
    return build_estimating_controller(values, law)


def row_name(scenario: Scenario, name: str) -> str:
    """The row's controller: the file's law for its own controller (as ``sil`` names it)."""
    return str(scenario.controller['law']) if name == FILE else name


def run(scenario: Scenario, controller: str, duration: float,
        control_rate: Optional[float] = None,
        overrides: Optional[Mapping[str, Value]] = None) -> SimulationResult:
    """Simulate one scenario with one of the study's controllers."""
    rate = control_rate or scenario.control_rate
    setup = build_plant(scenario.plant)
    if control_rate:   # a faster rate needs a plant step no longer than its period
        setup.integration_step = min(setup.integration_step, 1.0 / rate)
    return simulate(setup, controller_for(scenario, controller, overrides),
                    build_reference(scenario.controller), rate, duration)


def row(scenario: Scenario, controller: str, rate: float, duration: float,
        result: SimulationResult) -> Dict[str, object]:
    """The study's row of one run: what ran, the dead-zone, every metric (ROW_KEYS)."""
    trace = result.trace
    return {'scenario': scenario.name, 'controller': row_name(scenario, controller),
            'gains': 'file' if controller == FILE else 'preset', 'control_rate': rate,
            'duration': duration, **{key: scenario.plant[key] for key in DEADZONE_KEYS},
            **result.metrics,
            **compensation_metrics(trace['t'], trace['u'], trace['v'], trace['u_dl'])}
