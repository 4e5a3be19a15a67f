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

"""The batched core: many closed loops at once, each bit-identical to its scalar simulate()."""
import dataclasses

import numpy as np
import pytest

from pm_joint_ros.core.batch import BATCH_KEYS, batch_compatible, simulate_batch
from pm_joint_ros.core.parameters import build_plant, build_reference
from pm_joint_ros.core.scenarios import load_scenario, scenario_path
from pm_joint_ros.core.simulation import simulate
from pm_joint_ros.core.study_runs import controller_for

CONTROLLER = 'adaptive_inverse:inverse'
# five loops that differ in everything the batch carries per run: dead-zone, plant, input
# limit, disturbance, initial state, gains, update margin, reference; the last one diverges
VARIANTS = (
    ({}, {}),
    ({'deadzone_lower': -4.5, 'deadzone_upper': 1.5, 'slope_lower': 0.6, 'slope_upper': 1.4},
     {'alpha': 0.2, 'rate_breakpoint': 500.0}),
    ({'b0': 3.0, 'd1': 0.88, 'd2': 0.3, 'input_limit': 40.0, 'initial_position': 0.5},
     {'inverse_update_margin': 0.1, 'reference_amplitude': 0.5}),
    ({'disturbance_amplitude': 0.0, 'disturbance_frequency': 2.0, 'initial_velocity': 1.0},
     {'k': 6.0, 'zeta_max': 1.0}),
    ({}, {'k': 1000.0}),
)


def loops():
    """The scenarios of VARIANTS and their controllers (the gains over the preset's)."""
    base = load_scenario(scenario_path('case1_deadzone'))
    scenarios = [dataclasses.replace(base, plant={**base.plant, **plant},
                                     controller={**base.controller, **controller})
                 for plant, controller in VARIANTS]
    return scenarios, [controller_for(s, CONTROLLER, controller)
                       for s, (_, controller) in zip(scenarios, VARIANTS)]


@pytest.fixture(scope='module')
def batched_and_scalar():
    scenarios, controllers = loops()
    scalar = [simulate(build_plant(s.plant), c, build_reference(s.controller), 1000.0, 6.0)
              for s, c in zip(scenarios, controllers)]
    _, controllers = loops()
    batched = simulate_batch([build_plant(s.plant) for s in scenarios], controllers,
                             [build_reference(s.controller) for s in scenarios], 1000.0, 6.0)
    return batched, scalar


def test_five_batched_loops_of_6_s_have_the_traces_of_their_scalar_runs_bit_for_bit(
        batched_and_scalar):
    batched, scalar = batched_and_scalar
    for b, s in zip(batched, scalar):
        for key in BATCH_KEYS:
            assert np.array_equal(b.trace[key], s.trace[key]), key


def test_five_batched_loops_have_the_metrics_of_their_scalar_runs_diverged_one_too(
        batched_and_scalar):
    batched, scalar = batched_and_scalar
    assert [b.metrics for b in batched] == [s.metrics for s in scalar]
    assert [b.metrics['diverged_at'] for b in batched] == [None, None, None, None, 0.001]


def test_only_adaptive_inverse_on_the_normalized_plant_with_an_exact_sensor_is_batched(
        scenarios):
    def compatible(name: str, controller: str) -> bool:
        s = scenarios[name]
        return batch_compatible([build_plant(s.plant)], [controller_for(s, controller)],
                                s.control_rate)
    assert compatible('case2_deadzone', CONTROLLER)
    assert not compatible('case1_deadzone', 'adaptive_nn:default')
    assert not compatible('physical', CONTROLLER)
    assert not compatible('case1_encoder', CONTROLLER)
    assert not compatible('case1_valve', 'adaptive_inverse:inverse_valve')   # command limit
