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


"""The windowed metrics: the worst whole 20 s window from 20 s on, or the steady state."""
import numpy as np

from pm_joint_ros.core.metrics import compute_metrics, windows
from pm_joint_ros.core.scenarios import load_scenario, scenario_path
from pm_joint_ros.core.simulation import control_instant
from pm_joint_ros.core.study_runs import FILE, ROW_KEYS, row, run
from pm_joint_ros.core.uncertainty import load_uncertainty_set

PERIOD = 1_000_000   # ns: 1 kHz


def instants(seconds: float) -> np.ndarray:
    return np.array([control_instant(k, PERIOD) for k in range(int(seconds * 1000))])


def drifting(seconds: float):
    """e1 of 1e-4 rad but 1e-3 rad in [60, 80) s; u still but +-1 V each step in [40, 60) s."""
    t = instants(seconds)
    sign = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    e1 = 1e-4 * sign
    e1[(t >= 60.0) & (t < 80.0)] *= 10.0
    u = np.where((t >= 40.0) & (t < 60.0), sign, 0.0)
    return t, e1, u


def test_a_600_s_run_at_1_kHz_has_29_whole_windows_the_last_580_to_600_s():
    masks = windows(instants(600.0))
    assert len(masks) == 29
    assert [int(m.sum()) for m in masks] == [20000] * 29
    assert masks[-1][-1]


def test_the_worst_window_of_each_metric_is_its_own_1e_3_rad_and_2000_V_per_s():
    t, e1, u = drifting(100.0)
    metrics = compute_metrics(t, e1, u, u)
    assert np.isclose(metrics['rms_e1_worst_window'], 1e-3, rtol=1e-12)
    # 2 V a step over [40, 60): 2 x 19999 V in 19.999 s
    assert np.isclose(metrics['tv_u_worst_window'], 2000.0, rtol=1e-12)
    assert metrics['rms_e1_ss'] < 0.6e-3


def test_a_tail_shorter_than_a_window_is_left_out():
    t, e1, u = drifting(110.0)
    e1[t >= 100.0] = 1.0
    assert np.isclose(compute_metrics(t, e1, u, u)['rms_e1_worst_window'], 1e-3, rtol=1e-12)


def test_a_run_shorter_than_one_whole_window_after_20_s_has_the_steady_state_window():
    t, e1, u = drifting(39.0)
    e1[t >= 30.0] = 2e-3
    u[(t >= 10.0) & (t < 12.0)] = 3.0
    metrics = compute_metrics(t, e1, u, u)
    assert metrics['rms_e1_worst_window'] == metrics['rms_e1_ss']
    assert metrics['tv_u_worst_window'] == metrics['tv_u_ss']


def test_the_studys_row_of_a_20_s_run_has_the_steady_state_values_as_its_windowed_ones():
    scenario = load_scenario(scenario_path('case1_deadzone'))
    result = run(scenario, FILE, 20.0)
    r = row(scenario, FILE, scenario.control_rate, 20.0, result)
    assert {'rms_e1_worst_window', 'tv_u_worst_window'} <= set(ROW_KEYS)
    assert r['rms_e1_worst_window'] == r['rms_e1_ss'] < 2e-3     # 1.42e-3 rad
    assert r['tv_u_worst_window'] == r['tv_u_ss']


def test_a_sweep_file_may_bound_the_windowed_metrics(tmp_path):
    path = tmp_path / 'sweep.yaml'
    path.write_text('scenario: case1_deadzone\ncount: 1\nduration: 60.0\n'
                    'bars: {rms_e1_worst_window: 1.0e-3, tv_u_worst_window: 20.0}\n')
    assert load_uncertainty_set(path).bars == {'rms_e1_worst_window': 1e-3,
                                               'tv_u_worst_window': 20.0}
