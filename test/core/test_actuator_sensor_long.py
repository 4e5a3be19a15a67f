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

"""The real actuator and sensor over 200 and 600 s, over random joints and dead-zones (slow tier).

`tools/run_tests.sh -m slow` runs them (CI does). Bars of docs/actuator_sensor.md.
"""
import numpy as np
import pytest

from pm_joint_ros import study
from pm_joint_ros.core.metrics import total_variation_rate

from scenario_runs import rms_between, run_cache

pytestmark = pytest.mark.slow

LONG = 200.0
VALVE_BARS = [('case1_valve', study.FILE, 3e-4), ('case2_valve', study.FILE, 3e-4),
              ('physical', 'adaptive_inverse:inverse_valve', 3e-4)]
# the encoder files' and the realistic joint's bars of rms_e1 (docs/actuator_sensor.md §7), in
# every 20 s window of 600 s; tv_u's bar is 20 V/s for the three
DRIFT_BARS = [('case1_encoder', 5e-4), ('case2_encoder', 3e-4), ('physical_encoder', 1e-3)]
DRIFT_NAMES = [name for name, _ in DRIFT_BARS]
DRIFT = 600.0
# every run of 200 s the tests below look at, computed side by side
LONG_RUNS = [(name, controller) for name, controller, _ in VALVE_BARS] + [
    ('physical_encoder', study.FILE)]


def tv_between(trace: dict, start: float, end: float) -> float:
    """Total variation rate of u over start <= t < end, V/s (the metric tv_u_ss of a window)."""
    window = (trace['t'] >= start) & (trace['t'] < end)
    return total_variation_rate(trace['t'][window], trace['u'][window])


@pytest.fixture(scope='module')
def long_runs(scenarios):
    return run_cache(scenarios, LONG, LONG_RUNS)


@pytest.fixture(scope='module')
def drift_runs(scenarios):
    return run_cache(scenarios, DRIFT, [(name, study.FILE) for name in DRIFT_NAMES])


@pytest.mark.parametrize('name, controller, bar', VALVE_BARS)
def test_behind_a_12_V_valve_200_s_stay_smooth_and_within_3e_4_rad(
        long_runs, name, controller, bar):
    result = long_runs(name, controller)
    assert not result.metrics['diverged']
    assert tv_between(result.trace, 100.0, LONG) <= 5.0
    assert result.metrics['rms_e1_ss'] <= bar


@pytest.mark.parametrize('name, bar', DRIFT_BARS)
def test_every_20_s_window_of_600_s_tracks_within_the_bar(drift_runs, name, bar):
    """Measured, worst window: 3.41e-4 (Case 1), 1.34e-4 (Case 2), 7.61e-4 rad (realistic)."""
    metrics = drift_runs(name, study.FILE).metrics
    assert not metrics['diverged'] and metrics['rms_e1_worst_window'] <= bar


@pytest.mark.parametrize('name', DRIFT_NAMES)
def test_every_20_s_window_of_600_s_varies_the_command_by_at_most_20_V_per_s(drift_runs, name):
    """Measured, worst window: 15.0 V/s (Case 1), 9.5 V/s (Case 2), 10.5 V/s (realistic)."""
    assert drift_runs(name, study.FILE).metrics['tv_u_worst_window'] <= 20.0


@pytest.mark.parametrize('name', DRIFT_NAMES)
def test_the_weights_and_zeta_settle_within_10_percent_over_600_s(drift_runs, name):
    """500-600 s against 400-500 s; measured ||V_a|| -0.3, -0.2, -0.05 %; zeta 0 (its bound)."""
    state = drift_runs(name, study.FILE).adaptive_state
    last = state['t'] >= DRIFT - 100.0
    before = (state['t'] >= DRIFT - 200.0) & ~last
    for key in ('norm_Va', 'zeta'):
        assert np.mean(state[key][last]) == pytest.approx(np.mean(state[key][before]), rel=0.1)


def test_the_realistic_joint_stays_stable_within_1e_3_rad_over_200_s(long_runs):
    result = long_runs('physical_encoder', study.FILE)
    assert not result.metrics['diverged'] and max(abs(result.trace['u'])) <= 12.0
    assert rms_between(result.trace, 100.0, LONG) <= 1e-3


def test_the_realistic_joint_stays_within_20_V_per_s_over_100_to_200_s(long_runs):
    """Measured: 8.98 V/s (docs/actuator_sensor.md §12; its first tuned file 13.4, untuned 34)."""
    assert tv_between(long_runs('physical_encoder', study.FILE).trace, 100.0, LONG) <= 20.0


def test_20_random_physical_joints_behind_the_valve_all_smooth_18_within_2e_4_rad():
    rows = [study.row(s, 'adaptive_inverse:inverse_valve', s.control_rate, 20.0,
                      study.run(s, 'adaptive_inverse:inverse_valve', 20.0))
            for s in study.random_joint_scenarios(20, 1)]
    assert all(r['tv_u_ss'] <= 10.0 for r in rows)
    assert sum(r['rms_e1_ss'] <= 2e-4 for r in rows) >= 18


def test_the_20_random_dead_zones_behind_a_12_V_valve_are_all_within_the_bars():
    scenarios = study.random_deadzone_scenarios(20, 1, ('case1_valve', 'case2_valve'))
    for s in scenarios:
        metrics = study.run(s, study.FILE, 20.0).metrics
        assert metrics['rms_e1_ss'] <= 2e-4 and metrics['tv_u_ss'] <= 10.0, s.name
