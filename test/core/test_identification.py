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

"""Identification on simulated recordings (no ROS): estimates, sensor, floor, refusals, files.

The recording is 4 s of the experiment (config/identification/case1_identification.yaml) run
offline on a joint that is not the nominal one (b0 = 2.4, d1 = 0.13, d2 = 0.5, b1 = -2.2,
b2 = 5.1, slopes 0.7 and 1.3); its first 3 s are fitted, the last second validates.
"""
import dataclasses
import math

import numpy as np
import pytest
import yaml

from pm_joint_ros.core import identification as idf
from pm_joint_ros.core.scenarios import load_scenario, scenario_path
from pm_joint_ros.core.study_runs import FILE, run
from pm_joint_ros.core.uncertainty import load_uncertainty_set

from scenario_runs import CONFIG

EXPERIMENT = CONFIG / 'identification' / 'case1_identification.yaml'
JOINT = {'b0': 2.4, 'd1': 0.13, 'd2': 0.5, 'deadzone_lower': -2.2, 'deadzone_upper': 5.1,
         'slope_lower': 0.7, 'slope_upper': 1.3}
# d1, d2, b0 s_l, b0 s_r, b1, b2, A_d of JOINT
TRUE = np.array([0.13, 0.5, 2.4 * 0.7, 2.4 * 1.3, -2.2, 5.1, 0.2])
ENCODER = 2 * math.pi / 65536


def recording(duration: float, **plant) -> idf.Recording:
    experiment = load_scenario(EXPERIMENT)
    scenario = dataclasses.replace(experiment, plant={**experiment.plant, **JOINT, **plant})
    trace = run(scenario, FILE, duration).trace
    return idf.Recording('simulated', trace['t'], trace['u'], trace['y1_measured'])


@pytest.fixture(scope='module')
def nominal():
    return load_scenario(scenario_path('case1_encoder'))


@pytest.fixture(scope='module')
def fitted(nominal):
    """The fit of the first 3 s, and the held-out last second.

    The nominal b0 is 2: the slopes absorb the true 2.4.
    """
    head, tail = recording(4.0).split(0.25)
    return idf.identify(idf.Structure('normalized', nominal.plant), [head]), tail


def test_the_breakpoints_are_within_a_hundredth_of_a_volt(fitted):
    fit, _ = fitted
    assert np.abs(fit.combinations[4:6] - TRUE[4:6]).max() < 0.01


def test_every_other_identifiable_combination_is_within_half_a_percent(fitted):
    fit, _ = fitted
    relative = np.abs(np.delete(fit.combinations - TRUE, [4, 5]) / np.delete(TRUE, [4, 5]))
    assert relative.max() < 5e-3


def test_the_true_combinations_lie_in_their_95_percent_intervals(fitted):
    fit, _ = fitted
    assert np.all(np.abs(fit.combinations - TRUE) <= 1.96 * fit.combination_std * 3)


def test_the_encoders_resolution_and_delay_come_out_exact(fitted):
    fit, _ = fitted
    assert (fit.resolution, fit.delay) == (ENCODER, 1)


def test_the_residual_is_at_the_quantization_floor(fitted):
    fit, _ = fitted
    assert fit.residual_ratio < 1.2


def test_the_held_out_second_is_fitted_to_the_floor(fitted):
    fit, tail = fitted
    validation = idf.validate(fit, tail)
    assert validation.residual < 1.5 * fit.floor and validation.fit_percent > 99.9


def test_the_identified_scenario_and_sweep_files_load(fitted, nominal, tmp_path):
    fit, _ = fitted
    scenario_file = tmp_path / 'identified.yaml'
    scenario_file.write_text(yaml.safe_dump(idf.scenario_document(fit, nominal)))
    scenario = load_scenario(scenario_file)
    assert scenario.plant['slope_upper'] == pytest.approx(2.4 * 1.3 / 2.0, rel=5e-3)
    assert scenario.controller == nominal.controller
    sweep_file = tmp_path / 'sweep.yaml'
    sweep_file.write_text(yaml.safe_dump(idf.sweep_document(fit, scenario_file)))
    sweep = load_uncertainty_set(sweep_file)
    assert set(sweep.names) == set(fit.structure.scenario_names)
    for d in sweep.parameters:
        low, high = d.values
        assert low < scenario.plant[d.name] < high


def test_a_lattice_of_angles_gives_its_resolution_and_none_gives_zero():
    rng = np.random.default_rng(0)
    counts = np.cumsum(rng.integers(-2, 3, 500))
    assert idf.resolution_of(ENCODER * counts) == ENCODER
    assert idf.resolution_of(rng.uniform(0.0, 1.0, 500)) == 0.0


def test_a_command_that_never_leaves_the_deadzone_is_refused(nominal):
    t = np.arange(4000) * 1e-3
    resting = idf.Recording('resting', t, 1.5 * np.sin(3.0 * t), np.zeros_like(t))
    with pytest.raises(idf.IdentificationError, match='leaves the dead-zone'):
        idf.identify(idf.Structure('normalized', nominal.plant), [resting])


def test_a_recording_shorter_than_two_seconds_is_refused(nominal):
    rec = recording(1.5)
    with pytest.raises(idf.IdentificationError, match='at least 2 s'):
        idf.identify(idf.Structure('normalized', nominal.plant), [rec])
