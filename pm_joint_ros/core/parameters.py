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

"""Every parameter of the plant and the controller, and the one place that turns values into them.

Each parameter is a field of one of the classes below or of the core classes they list
(``parameter_fields.parameter``); its default, unit, range, description and whether it may change
at run time are stated there once. The nodes declare :data:`CONTROLLER_PARAMETERS` and
:data:`PLANT_PARAMETERS` as ROS parameters, the study reads scenario files into the same values
(``scenarios.py``), and both build their core objects with the same ``build_*`` functions, by
keyword. ``python -m pm_joint_ros.ros.parameter_list`` prints them all, the recorder's too,
as ``docs/parameters.md``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Mapping, Sequence, Tuple

from .closed_loop_watch import ClosedLoopSettings, ClosedLoopWatch
from .control_law import (PRESETS, ControlLaw, Gains, Law, LawLimits, NetworkStructure,
                          OracleInverse)
from .deadzone import Actuator, DeadZone
from .deadzone_inverse import InverseBounds
from .model import Disturbance, MusclePair, NormalizedPlant, PhysicalPlant
from .observer import ObserverSettings, StateEstimatingController
from .parameter_fields import (ParameterError, ParameterSpec, Value, build, check_fields,
                               parameter, specs_of)
from .reference import Reference, ReferenceParameters
from .sensor import SensorModel
from .simulation import PlantSetup


def control_rate() -> float:
    """The control rate, a parameter of both nodes (a scenario file gives it under ``/**``)."""
    return parameter(1000.0, 'Control rate: the controller samples the state and holds its '
                     'command for 1/control_rate s', unit='Hz', low=1.0, high=1e5)


@dataclass(frozen=True)
class ControllerOptions:
    """What the controller node runs and how it treats a silent plant."""

    control_rate: float = control_rate()
    law: str = parameter(Law.ADAPTIVE_NN.value, "Control law: the paper's adaptive_nn, the "
                         'ablations pd and nn_no_compensator, or adaptive_inverse '
                         '(nn_no_compensator followed by an adaptive dead-zone inverse)',
                         choices=tuple(x.value for x in Law))
    preset: str = parameter('default', 'Gain preset: paper (Sec. IV as printed), default '
                            '(alpha = 0.1, positive leakages), inverse (the default with '
                            'alpha = 0.12, for adaptive_inverse), inverse_valve (inverse with '
                            'leak_zeta 0.01, behind a valve limit) or inverse_observer '
                            '(inverse_valve with branch_filter 0.2, with velocity_source '
                            'observer)', choices=tuple(PRESETS))
    state_timeout: float = parameter(0.5, 'Time (of the node clock) without a valid '
                                     'joint_states after which the controller stops commanding '
                                     '(publishes 0 V once); 0 disables', unit='s', low=0.0,
                                     high=3600.0, dynamic=True)

    def __post_init__(self) -> None:
        check_fields(self)


@dataclass(frozen=True)
class PlantOptions:
    """How the plant node simulates: the model form, the initial state, the clock."""

    control_rate: float = control_rate()
    model: str = parameter('normalized', 'Plant form: normalized (b0, d1, d2) or physical (the '
                           'PM pair of eqs. 1-3)', choices=('normalized', 'physical'))
    initial_position: float = parameter(1.0, 'theta(0)', unit='rad', low=-10.0, high=10.0)
    initial_velocity: float = parameter(0.0, "theta'(0)", unit='rad/s', low=-100.0, high=100.0)
    integration_step: float = parameter(1e-3, 'Largest RK4 step (the hold period is split into '
                                        'equal steps no larger)', unit='s', low=1e-6, high=1e-3)
    time_mode: str = parameter('wall', 'wall: integrate on a wall timer; sim: own /clock and '
                               'advance one control period per command (lockstep with the '
                               'controller)', choices=('wall', 'sim'))
    real_time_factor: float = parameter(0.0, 'sim mode: simulated seconds per wall second; 0 '
                                        'runs as fast as the controller answers', low=0.0,
                                        high=1e4, dynamic=True)
    command_timeout: float = parameter(0.5, 'wall mode: time without a voltage_command after '
                                       'which the safe input 0 V is applied; 0 disables',
                                       unit='s', low=0.0, high=3600.0, dynamic=True)
    start_subscribers: int = parameter(1, 'sim mode: start the lockstep once joint_states has '
                                       'this many subscribers (the controller, plus any monitor '
                                       'or recorder)', low=1, high=100)
    publish_rate: float = parameter(1000.0, 'wall mode: rate of the integration timer and of '
                                    'joint_states', unit='Hz', low=1.0, high=1e4)

    def __post_init__(self) -> None:
        check_fields(self)


# Each node's parameters are the fields of these classes, in this order.
CONTROLLER_CLASSES = (ControllerOptions, Gains, NetworkStructure, InverseBounds, LawLimits,
                      ObserverSettings, ClosedLoopSettings, ReferenceParameters)
PLANT_CLASSES = (PlantOptions, NormalizedPlant, MusclePair, DeadZone, Actuator, Disturbance,
                 SensorModel)
CONTROLLER_PARAMETERS: Tuple[ParameterSpec, ...] = specs_of(*CONTROLLER_CLASSES)
PLANT_PARAMETERS: Tuple[ParameterSpec, ...] = specs_of(*PLANT_CLASSES)
NODE_PARAMETERS: Dict[str, Tuple[ParameterSpec, ...]] = {'plant': PLANT_PARAMETERS,
                                                         'controller': CONTROLLER_PARAMETERS}


def defaults(specs: Sequence[ParameterSpec], preset: str = 'default') -> Dict[str, Value]:
    """Default values; the gains take the given preset's values."""
    gains = PRESETS[preset]
    return {s.name: getattr(gains, s.name) if s.from_preset else s.default for s in specs}


def resolve(specs: Sequence[ParameterSpec], given: Mapping[str, Any]) -> Dict[str, Value]:
    """Checked values of every spec: ``given`` over the defaults (gains over the preset's).

    Names not in ``specs`` are refused, so a typo does not pass unnoticed.
    """
    known = {s.name for s in specs}
    unknown = sorted(set(given) - known)
    if unknown:
        raise ParameterError(f"unknown parameter '{unknown[0]}': expected one of "
                             + ', '.join(sorted(known)))
    by_name = {s.name: s for s in specs}
    preset = by_name['preset'].check(given['preset']) if 'preset' in given and \
        'preset' in by_name else 'default'
    values = defaults(specs, preset)
    for name, value in given.items():
        values[name] = by_name[name].check(value)
    return values


def build_controller_options(values: Mapping[str, Value]) -> ControllerOptions:
    return build(ControllerOptions, values)


def build_plant_options(values: Mapping[str, Value]) -> PlantOptions:
    return build(PlantOptions, values)


def build_gains(values: Mapping[str, Value]) -> Gains:
    return build(Gains, values)


def build_controller(values: Mapping[str, Value]) -> ControlLaw:
    """The control law alone, fed the state as given (see build_estimating_controller)."""
    return ControlLaw(gains=build_gains(values), structure=build(NetworkStructure, values),
                      law=Law(build_controller_options(values).law),
                      inverse_bounds=build(InverseBounds, values), limits=build(LawLimits, values))


def build_oracle(values: Mapping[str, Value], deadzone: DeadZone) -> OracleInverse:
    """``nn_no_compensator`` with these gains and limits, then the exact inverse of deadzone."""
    return OracleInverse(deadzone, gains=build_gains(values),
                         structure=build(NetworkStructure, values),
                         limits=build(LawLimits, values))


def build_estimating_controller(values: Mapping[str, Value], law) -> StateEstimatingController:
    """``law`` fed the controller's view of the state: velocity_source and its observer."""
    return StateEstimatingController(law, build(ObserverSettings, values))


def build_closed_loop_watch(values: Mapping[str, Value], lockstep: bool) -> ClosedLoopWatch:
    """When the controller node's law adapts and starts again (closed_loop_watch.py)."""
    return ClosedLoopWatch(build(ClosedLoopSettings, values), lockstep)


def build_reference(values: Mapping[str, Value]) -> Reference:
    return build(ReferenceParameters, values).trajectory()


def build_muscles(values: Mapping[str, Value]) -> MusclePair:
    return build(MusclePair, values)


def build_actuator(values: Mapping[str, Value]) -> Actuator:
    return build(Actuator, values, deadzone=build(DeadZone, values))


def build_plant(values: Mapping[str, Value]) -> PlantSetup:
    options = build_plant_options(values)
    disturbance = build(Disturbance, values)
    if options.model == 'physical':
        plant = PhysicalPlant(muscles=build_muscles(values), disturbance=disturbance)
    else:
        plant = build(NormalizedPlant, values, disturbance=disturbance)
    return PlantSetup(plant=plant, actuator=build_actuator(values),
                      initial_state=(options.initial_position, options.initial_velocity),
                      integration_step=options.integration_step,
                      sensor=build(SensorModel, values))
