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

"""Scenario files: one source of truth for every parameter, checked with a readable reason."""
import math
import re
from dataclasses import dataclass

import pytest

from pm_joint_ros.core.control_law import PRESETS, Gains
from pm_joint_ros.core.deadzone import DeadZone
from pm_joint_ros.core.parameter_fields import build, check_fields, parameter, specs_of
from pm_joint_ros.core.parameters import (CONTROLLER_PARAMETERS, PLANT_PARAMETERS,
                                          ParameterError, build_controller, build_plant)
from pm_joint_ros.core.scenarios import load_scenario


def test_config_holds_the_papers_three_cases_and_the_physical_joint(scenarios):
    assert set(scenarios) >= {'case1_no_deadzone', 'case1_deadzone', 'case2_deadzone',
                              'physical'}


def test_case_2_file_holds_the_papers_constants(scenarios):
    plant = scenarios['case2_deadzone'].plant
    assert (plant['b0'], plant['d1'], plant['d2']) == (3.0, 0.88, 0.3)
    assert (plant['deadzone_lower'], plant['deadzone_upper']) == (-3.0, 4.0)
    assert (plant['initial_position'], plant['initial_velocity']) == (1.0, 0.0)
    assert scenarios['case2_deadzone'].control_rate == 1000.0


def test_shared_section_reaches_both_nodes(tmp_path):
    path = tmp_path / 's.yaml'
    path.write_text('/**:\n  ros__parameters:\n    control_rate: 2000.0\n')
    scenario = load_scenario(path)
    assert scenario.plant['control_rate'] == scenario.controller['control_rate'] == 2000.0


def test_gains_not_given_come_from_the_preset(tmp_path):
    path = tmp_path / 's.yaml'
    path.write_text('controller:\n  ros__parameters:\n    preset: paper\n    k: 6.0\n')
    gains = build_controller(load_scenario(path).controller).gains
    assert gains.k == 6.0 and gains.alpha == PRESETS['paper'].alpha == 0.01


def test_every_parameter_has_a_description_and_a_default_of_its_type():
    for spec in PLANT_PARAMETERS + CONTROLLER_PARAMETERS:
        assert spec.description and spec.check(spec.default) == spec.default


def write(tmp_path, text):
    path = tmp_path / 'bad.yaml'
    path.write_text(text)
    return path


@pytest.mark.parametrize('text, words', [
    ('plant:\n  ros__parameters:\n    b0: -1.0\n', ["'b0'", 'out of range', '[1e-06, 10000]']),
    ('plant:\n  ros__parameters:\n    b0: 2\n', ["'b0'", 'wrong type', '8.0']),
    ('plant:\n  ros__parameters:\n    bo: 2.0\n', ["unknown parameter 'bo'"]),
    ('controller:\n  ros__parameters:\n    law: pid\n', ["'law'", 'adaptive_nn, pd']),
    ('plant:\n  ros__parameters:\n    deadzone_lower: 1.0\n', ["'deadzone_lower'", '[-1000, 0]']),
    ('plant: [1, 2\n', ['malformed YAML', 'line']),
    ('- 1\n', ['expected a ROS 2 parameter file']),
    ('plant:\n  b0: 2.0\n', ["'plant' has no 'ros__parameters'"]),
])
def test_a_bad_file_is_refused_with_its_name_and_the_reason(tmp_path, text, words):
    path = write(tmp_path, text)
    with pytest.raises(ParameterError) as err:
        load_scenario(path)
    message = str(err.value)
    assert str(path) in message and '\n' not in message
    for word in words:
        assert word in message


def test_a_missing_file_is_refused_with_its_name(tmp_path):
    with pytest.raises(ParameterError, match='nothere.yaml: cannot read'):
        load_scenario(tmp_path / 'nothere.yaml')


def test_the_physical_file_builds_the_physical_plant(scenarios):
    setup = build_plant(scenarios['physical'].plant)
    assert type(setup.plant).__name__ == 'PhysicalPlant'
    assert setup.actuator.limit == 12.0


@dataclass(frozen=True)
class OneMoreGain:
    """What adding a parameter takes: one field with its metadata."""

    stiction: float = parameter(0.5, 'Made-up gain', unit='V', low=0.0, high=2.0, dynamic=True)

    def __post_init__(self) -> None:
        check_fields(self)


def test_one_field_gives_the_spec_with_its_range_unit_and_run_time_flag():
    spec, = specs_of(OneMoreGain)
    assert (spec.name, spec.default, spec.unit, spec.low, spec.high, spec.dynamic) == (
        'stiction', 0.5, 'V', 0.0, 2.0, True)
    assert spec.text == 'Made-up gain [V]'
    assert build(OneMoreGain, {'stiction': 1.5}) == OneMoreGain(stiction=1.5)


@pytest.mark.parametrize('value, words', [(2.5, 'out of range: expected float in [0, 2]'),
                                          (1, 'wrong type'), (math.nan, 'out of range')])
def test_a_value_outside_the_fields_spec_is_refused_naming_it(value, words):
    spec, = specs_of(OneMoreGain)
    with pytest.raises(ParameterError, match=re.escape(f"parameter 'stiction' = {value!r}")) \
            as err:
        spec.check(value)
    assert words in str(err.value)


def test_an_object_built_in_code_obeys_the_same_ranges():
    with pytest.raises(ParameterError, match="parameter 'stiction' = 3.0 is out of range"):
        OneMoreGain(stiction=3.0)
    with pytest.raises(ParameterError, match="parameter 'alpha' = 0.0 is out of range"):
        Gains(alpha=0.0)
    with pytest.raises(ParameterError, match="parameter 'deadzone_lower' = 1.0"):
        DeadZone(lower=1.0)


def test_a_parameter_declared_twice_for_one_node_is_an_error():
    with pytest.raises(TypeError, match="'stiction' is declared twice"):
        specs_of(OneMoreGain, OneMoreGain)
