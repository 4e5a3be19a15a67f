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

"""Long runs with the `default` preset: the weights stay bounded and tracking does not decay.

One hour of simulated time through the offline simulation (the nodes' step functions; five
minutes through the nodes in lockstep: ``test/ros/test_long_lockstep.py``). Marked slow:
`tools/run_tests.sh -m slow` runs them (CI does); the default run leaves them out.
"""
import numpy as np
import pytest

from scenario_runs import rms_between, run_cache

pytestmark = pytest.mark.slow

HOUR = 3600.0
SCENARIOS = ('case1_deadzone', 'case2_deadzone', 'case1_no_deadzone')


@pytest.fixture(scope='module')
def hour_runs(scenarios):
    return run_cache(scenarios, HOUR, [(name, 'adaptive_nn:default') for name in SCENARIOS])


# Largest values seen over the hour, in all three scenarios: ||V_a|| 0.334, ||V_b|| 0.452,
# ||W_b|| 1.024, zeta 1.574, all in the first half hour. The bound asserted is twice that.
BOUNDS = {'norm_Va': 0.67, 'norm_Vb': 0.9, 'norm_Wb': 2.05, 'zeta': 3.15}


@pytest.mark.parametrize('name', SCENARIOS)
def test_over_one_hour_every_weight_norm_and_zeta_stay_bounded_and_do_not_grow(hour_runs,
                                                                               name):
    result = hour_runs(name)
    state = result.adaptive_state
    assert result.metrics['diverged_at'] is None and state['t'][-1] >= HOUR - 1.0
    second_half = state['t'] >= HOUR / 2
    for key, bound in BOUNDS.items():
        assert np.max(np.abs(state[key])) <= bound, key
        assert np.max(np.abs(state[key][second_half])) <= \
            np.max(np.abs(state[key][~second_half])), key


@pytest.mark.parametrize('name', SCENARIOS)
def test_over_one_hour_the_last_10_minutes_track_within_2x_of_minutes_1_to_10(hour_runs, name):
    """Measured: 1.21x (Case 1), 1.23x (Case 2), 1.87x (no dead-zone)."""
    result = hour_runs(name)
    last = rms_between(result.trace, HOUR - 600.0, HOUR)
    first = rms_between(result.trace, 60.0, 600.0)
    assert last <= 2 * first


# The hour's first 600 s are the run of 600 s (one deterministic step after the other).
@pytest.mark.parametrize('name', ['case1_deadzone', 'case2_deadzone', pytest.param(
    'case1_no_deadzone', marks=pytest.mark.xfail(
        strict=True, reason='known: without dead-zone the leakage of (23) lets zeta decay '
        '(1.56 -> 0.26 by 600 s) and the last 100 s track 6x worse than 5-100 s'))])
def test_over_600_s_the_last_100_s_track_within_2x_of_seconds_5_to_100(hour_runs, name):
    result = hour_runs(name)
    assert rms_between(result.trace, 500.0, 600.0) <= 2 * rms_between(result.trace, 5.0, 100.0)
