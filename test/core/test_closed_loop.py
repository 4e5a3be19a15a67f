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

"""Closed loop, offline: the acceptance bars of the foundation (1 kHz, 20 s unless stated)."""
import numpy as np
import pytest

from pm_joint_ros.core.metrics import METRIC_KEYS

from scenario_runs import run_cache

DEADZONE_SCENARIOS = ['case1_deadzone', 'case2_deadzone']


@pytest.fixture(scope='module')
def results(scenarios):
    """(scenario, controller) -> SimulationResult over 20 s, computed once."""
    return run_cache(scenarios, 20.0)


@pytest.mark.parametrize('name', DEADZONE_SCENARIOS)
def test_default_tracks_within_2e_3_rad_with_the_dead_zone(results, name):
    assert results(name, 'adaptive_nn:default').metrics['rms_e1_ss'] <= 2e-3


@pytest.mark.parametrize('name', DEADZONE_SCENARIOS)
def test_default_is_at_least_10_times_better_than_pd_with_the_dead_zone(results, name):
    default = results(name, 'adaptive_nn:default').metrics['rms_e1_ss']
    assert 10 * default <= results(name, 'pd:default').metrics['rms_e1_ss']


def test_default_tracks_within_5e_4_rad_without_the_dead_zone(results):
    assert results('case1_no_deadzone', 'adaptive_nn:default').metrics['rms_e1_ss'] <= 5e-4


@pytest.mark.parametrize('name', DEADZONE_SCENARIOS + ['case1_no_deadzone'])
def test_default_run_has_no_non_finite_value_anywhere(results, name):
    result = results(name, 'adaptive_nn:default')
    assert not result.metrics['diverged']
    assert result.trace['t'].size == 20000
    assert all(np.isfinite(values).all() for values in result.trace.values())
    assert all(np.isfinite(values).all() for values in result.adaptive_state.values())


def test_paper_preset_at_1_khz_on_case_2_is_reported_as_diverged(results):
    metrics = results('case2_deadzone', 'adaptive_nn:paper').metrics
    assert metrics['diverged'] is True and 0.0 <= metrics['diverged_at'] < 20.0
    assert set(METRIC_KEYS) <= set(metrics)
    assert all(np.isfinite(v) for v in metrics.values() if isinstance(v, float))


def test_paper_preset_at_10_khz_on_case_2_tracks_within_5e_4_rad(results):
    metrics = results('case2_deadzone', 'adaptive_nn:paper', 10000.0).metrics
    assert not metrics['diverged'] and metrics['rms_e1_ss'] <= 5e-4


def test_oracle_inverse_with_dead_zone_matches_no_dead_zone(results):
    oracle = results('case1_deadzone', 'oracle_inverse:default').metrics['rms_e1_ss']
    assert oracle == pytest.approx(results('case1_no_deadzone', 'nn_no_compensator:default')
                                   .metrics['rms_e1_ss'], rel=1e-3)
