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

"""SIL runs over real rclpy and DDS: lockstep reproduces the offline simulation exactly."""
import dataclasses
import json
import math

import numpy as np
import pytest
import yaml

from pm_joint_ros.core.control_law import PRESETS
from pm_joint_ros.core.parameters import (build_controller, build_estimating_controller,
                                          build_plant, build_reference)
from pm_joint_ros.core.scenarios import load_scenario
from pm_joint_ros.core.simulation import simulate
from pm_joint_ros import study
from pm_joint_ros.ros.sil_run import run_sil

from ros_harness import new_domain_id
from scenario_runs import CONFIG, scenario

CASE1 = CONFIG / 'case1_deadzone.yaml'
COUNT = 2 * math.pi / 65536     # one count of the 16-bit encoder


def offline(name: str, duration: float):
    s = scenario(name)
    return simulate(build_plant(s.plant), build_controller(s.controller),
                    build_reference(s.controller), s.control_rate, duration).trace


@pytest.fixture(scope='module')
def case1_20s():
    """20 s of Case 1 with dead-zone, in one process, simulated-time lockstep."""
    return run_sil(CASE1, 20.0, domain_id=new_domain_id())


def test_sil_tracks_case1_deadzone_within_2e_3_rad(case1_20s):
    assert case1_20s.samples.instants() == 20000
    assert case1_20s.metrics['rms_e1_ss'] <= 2e-3


def test_sil_trajectory_equals_the_offline_simulation_to_1e_9_rad(case1_20s):
    live, reference = case1_20s.samples.trace(), offline('case1_deadzone', 20.0)
    assert live['t'] == pytest.approx(reference['t'], abs=1e-12)
    assert np.max(np.abs(live['y1'] - reference['y1'])) <= 1e-9
    assert np.max(np.abs(live['u'] - reference['u'])) <= 1e-9


def test_sil_metrics_equal_the_offline_metrics(case1_20s):
    s = scenario('case1_deadzone')
    result = simulate(build_plant(s.plant), build_controller(s.controller),
                      build_reference(s.controller), s.control_rate, 20.0)
    for key in ('rms_e1', 'rms_e1_ss', 'max_u', 'rms_v', 'tv_u_ss', 'zeta', 'norm_Wb'):
        assert case1_20s.metrics[key] == pytest.approx(result.metrics[key], rel=1e-9), key


def test_two_sil_runs_of_one_configuration_give_identical_joint_states(domain_id):
    first = run_sil(CASE1, 2.0, domain_id=domain_id)
    second = run_sil(CASE1, 2.0, domain_id=domain_id)
    assert len(first.samples.states) >= 2000
    assert first.samples.states == second.samples.states


def test_sil_in_two_processes_equals_the_offline_simulation(domain_id):
    result = run_sil(CONFIG / 'case2_deadzone.yaml', 2.0, processes=True, domain_id=domain_id)
    live, reference = result.samples.trace(), offline('case2_deadzone', 2.0)
    assert live['t'].size == 2000
    assert np.max(np.abs(live['y1'] - reference['y1'])) <= 1e-9


def test_sil_on_the_events_executor_equals_the_offline_simulation(domain_id):
    result = run_sil(CASE1, 2.0, domain_id=domain_id, executor_kind='events')
    live, reference = result.samples.trace(), offline('case1_deadzone', 2.0)
    assert live['t'].size == 2000
    assert np.max(np.abs(live['y1'] - reference['y1'])) <= 1e-9
    assert np.max(np.abs(live['u'] - reference['u'])) <= 1e-9


def test_wall_clock_run_tracks_loosely(domain_id, tmp_path):
    """The physical joint at 500 Hz, what Python ROS 2 holds here in wall-clock time.

    The joint is valve-limited and at rest on 0 V, so late periods cannot run it away
    (docs/benchmarks.md).
    """
    params = yaml.safe_load((CONFIG / 'physical.yaml').read_text())
    params['/**']['ros__parameters']['control_rate'] = 500.0
    params['plant']['ros__parameters']['publish_rate'] = 500.0
    scenario_file = tmp_path / 'physical_500hz.yaml'
    scenario_file.write_text(yaml.safe_dump(params))
    result = run_sil(scenario_file, 3.0, time_mode='wall', domain_id=domain_id)
    trace = result.samples.trace()
    assert trace['t'].size > 100 and trace['t'][-1] >= 2.5
    late = trace['t'] >= 1.5          # after the start-up transient
    assert np.sqrt(np.mean(trace['e1'][late] ** 2)) < 0.05


def test_study_and_sil_of_one_edited_file_agree_on_rms_e1_ss(tmp_path, domain_id):
    edited = tmp_path / 'case1_k6.yaml'
    edited.write_text(CASE1.read_text().replace('    preset: default\n',
                                                '    preset: default\n    k: 6.0\n'))
    live = run_sil(edited, 6.0, domain_id=domain_id)
    assert study.main(['--duration', '6', '--out', str(tmp_path / 'study'), '--scenario',
                       str(edited), '--controller', 'file', '--no-figures']) == 0
    row, = json.loads((tmp_path / 'study' / 'study.json').read_text())
    assert (row['controller'], row['gains']) == ('adaptive_nn', 'file')
    assert row['rms_e1_ss'] == pytest.approx(live.metrics['rms_e1_ss'], abs=1e-6)


def test_controller_node_runs_adaptive_inverse_in_lockstep_as_offline(tmp_path, scenarios,
                                                                      domain_id):
    text = (CONFIG / 'case2_deadzone.yaml').read_text()
    params = tmp_path / 'case2_inverse.yaml'
    params.write_text(text.replace('law: adaptive_nn', 'law: adaptive_inverse')
                      .replace('preset: default', 'preset: inverse'))
    live = run_sil(params, 2.0, domain_id=domain_id).samples.trace()
    s = scenarios['case2_deadzone']
    values = {**s.controller, **dataclasses.asdict(PRESETS['inverse']),
              'law': 'adaptive_inverse', 'preset': 'inverse'}
    offline = simulate(build_plant(s.plant), build_controller(values),
                       build_reference(s.controller), s.control_rate, 2.0).trace
    assert live['t'].size == 2000
    assert np.max(np.abs(live['u'] - offline['u'])) <= 1e-9
    assert np.max(np.abs(live['y1'] - offline['y1'])) <= 1e-9


def test_with_the_encoder_noise_and_observer_lockstep_equals_the_offline_run(
        tmp_path, domain_id):
    params = yaml.safe_load((CONFIG / 'physical_encoder.yaml').read_text())
    params['plant']['ros__parameters'].update(position_noise=2e-5, sensor_seed=3)
    edited = tmp_path / 'noisy_encoder.yaml'
    edited.write_text(yaml.safe_dump(params))
    live = run_sil(edited, 2.0, domain_id=domain_id).samples.trace()
    s = load_scenario(edited)
    reference = simulate(build_plant(s.plant),
                         build_estimating_controller(s.controller, build_controller(s.controller)),
                         build_reference(s.controller), s.control_rate, 2.0).trace
    assert live['t'].size == 2000
    assert np.max(np.abs(live['y1'] - reference['y1'])) <= 1e-9     # the true angle
    assert np.max(np.abs(live['u'] - reference['u'])) <= 1e-9
    assert np.max(np.abs(reference['y1_measured'] - reference['y1'])) > COUNT   # noisy indeed
